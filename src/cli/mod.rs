//! The `cfbs` command line: `run`, `demo`.
//!
//! Exit codes: 0 every check passed, 1 a check failed, 2 bad input (the message names the
//! file, the field and the reason) or an output that could not be written.

use crate::checks::Status;
use crate::fault::Fault;
use crate::report::RunReport;
use crate::run::{run_scenario, RunError};
use crate::scenario::{self, Files, DEFAULT_SCENARIO};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Checked stability for behavior-based command-filtered backstepping control.
#[derive(Debug, Parser)]
#[command(name = "cfbs", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate a scenario, run every check, write trace.csv, report.json, report.md and figures.
    Run {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Output folder (created if missing).
        #[arg(short, long, default_value = "cfbs-out")]
        out: PathBuf,
        /// Inject a known defect (repeatable): skip-filter-reset, drop-backstepping, zero-dwell, flip-roll-sign.
        #[arg(long = "fault", value_name = "NAME")]
        faults: Vec<Fault>,
    },
    /// Run the embedded default scenario (the AUV's triangle in the pool, sec. 5.2.1) into ./cfbs-out.
    Demo {
        /// Output folder.
        #[arg(short, long, default_value = "cfbs-out")]
        out: PathBuf,
    },
}

/// Runs the CLI on parsed arguments.
pub fn main(cli: Cli) -> ExitCode {
    let (parsed, file, out, faults) = match cli.command {
        Command::Run { scenario, out, faults } => (scenario::load(&scenario), scenario.display().to_string(), out, faults),
        Command::Demo { out } => (
            scenario::parse_with(DEFAULT_SCENARIO, "<embedded auv_triangle.toml>", Files::Embedded),
            "<embedded auv_triangle.toml>".to_string(),
            out,
            Vec::new(),
        ),
    };
    let scn = match parsed {
        Ok(s) => s,
        Err(e) => {
            eprintln!("cfbs: bad scenario: {e}");
            return ExitCode::from(2);
        }
    };
    match run_scenario(&scn, &file, &faults, Some(&out)) {
        Ok(report) => {
            print_summary(&report, &out);
            ExitCode::from(if report.passed { 0 } else { 1 })
        }
        Err(e @ RunError::Input(_)) => {
            eprintln!("cfbs: bad input: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("cfbs: {e}");
            ExitCode::from(2)
        }
    }
}

fn print_summary(r: &RunReport, out: &std::path::Path) {
    println!("cfbs {}: {}", r.cfbs_version, r.scenario);
    if !r.faults.is_empty() {
        println!("faults injected: {}", r.faults.join(", "));
    }
    for c in &r.checks {
        let who = c.behavior.as_deref().map(|b| format!(" [{b}]")).unwrap_or_default();
        let tag = match c.status {
            Status::Passed => "PASS",
            Status::Failed => "FAIL",
            Status::OutsideAssumptions => "N/A ",
        };
        println!("  {tag} {}{who}: {}", c.name, c.summary);
    }
    println!(
        "  {} switches; {} steps in {:.3} s",
        r.switches.len(),
        r.simulation.steps,
        r.simulation.seconds
    );
    println!(
        "{} -> {}",
        if r.passed { "all checks passed" } else { "A CHECK FAILED" },
        out.display()
    );
}
