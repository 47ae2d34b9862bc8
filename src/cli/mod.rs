//! The `cfbs` command line: `run`, `demo`.
//!
//! Exit codes of `run`/`demo`: 0 every check passed, 1 a check failed, 2 bad input (the
//! message names the file, the field and the reason) or an output that could not be
//! written, 3 not verified (no check failed, but one was outside the theorem's assumptions).

use crate::checks::Status;
use crate::fault::Fault;
use crate::registry::Registry;
use crate::report::RunReport;
use crate::run::{RunError, RunOptions};
use crate::scenario::{Files, DEFAULT_SCENARIO};
use crate::vehicle::scenario::run_scenario_with;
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
        /// Inject a known defect (repeatable; docs/CHECKS.md says which check catches each).
        #[arg(long = "fault", value_name = "NAME", value_parser = fault_names())]
        faults: Vec<Fault>,
        /// Seconds between trace.csv rows (default 0.01; 1 makes a 400 s run's trace 100x smaller).
        #[arg(long, value_name = "SECONDS", default_value_t = crate::report::csv::OUTPUT_PERIOD, allow_hyphen_values = true)]
        trace_period: f64,
    },
    /// Certify a gain set: every stability claim, found with clarabel and re-verified in exact arithmetic.
    Certify {
        /// The gains file (TOML).
        gains: PathBuf,
        /// The vehicle file the gains' saturation margins are about ([SYSTEM.saturation]):
        /// written into the certified gains, so that the margins are derived and checked.
        #[arg(long)]
        vehicle: Option<PathBuf>,
        /// Where to write the certificate (JSON); `-` for standard output.
        #[arg(short, long, allow_hyphen_values = true)]
        output: PathBuf,
    },
    /// Re-verify a certificate exactly, without any solver (and, with --gains, that it is for those gains).
    Check {
        /// The certificate (JSON).
        certificate: PathBuf,
        /// A gains file the certificate must be for.
        #[arg(long)]
        gains: Option<PathBuf>,
        /// The vehicle file the --gains file's saturation margins were certified with.
        #[arg(long, requires = "gains")]
        vehicle: Option<PathBuf>,
        /// Also write the verdicts as JSON here (`-` for standard output): every claim's
        /// verdict, its verified rate and gain exact and as floats, and every problem.
        #[arg(long, allow_hyphen_values = true)]
        json: Option<PathBuf>,
    },
    /// Compare a gain change: certify both, run the scenarios of the vehicles the gains are for with each, side by side.
    Regress {
        /// The gains in use.
        #[arg(long)]
        baseline: PathBuf,
        /// The proposed gains.
        #[arg(long)]
        candidate: PathBuf,
        /// Folder of scenarios (every scenario in it of a vehicle the gains have a table for is run with both gain sets).
        #[arg(long, default_value = "scenarios")]
        scenarios: PathBuf,
        /// Allowed relative worsening of a tracking error (0.25 = 25 %).
        #[arg(long, default_value_t = 0.25)]
        threshold: f64,
        /// Also write the comparison as JSON here.
        #[arg(long)]
        json: Option<PathBuf>,
        /// The vehicle file the gains' saturation margins are about: compared claim by claim too.
        #[arg(long)]
        vehicle: Option<PathBuf>,
    },
    /// Search a polynomial Lyapunov function by SOS and prove it in exact arithmetic.
    #[cfg(feature = "sos")]
    Sos {
        /// The problem file (TOML: variables, field, degree, epsilon?, strict?).
        problem: PathBuf,
        /// Also write the result as JSON here (`-` for standard output): whether it is
        /// proved, `V` with its exact rational coefficients, and what the proof shows.
        #[arg(long, allow_hyphen_values = true)]
        json: Option<PathBuf>,
    },
    /// Randomized missions at scale (any vehicle with a campaign generator): draw, simulate and check a campaign's missions on every core.
    Campaign(CampaignArgs),
    /// Run the embedded default scenario (the AUV's triangle in the pool, sec. 5.2.1) into ./cfbs-out.
    Demo {
        /// Output folder.
        #[arg(short, long, default_value = "cfbs-out")]
        out: PathBuf,
        /// Seconds between trace.csv rows (default 0.2, a folder under 10 MB; 0.01 for every step).
        #[arg(long, value_name = "SECONDS", default_value_t = DEMO_TRACE_PERIOD, allow_hyphen_values = true)]
        trace_period: f64,
    },
}

/// `cfbs campaign SPEC --out DIR` or `cfbs campaign merge DIR... --out DIR`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct CampaignArgs {
    /// Merge shards instead of running.
    #[command(subcommand)]
    pub merge: Option<CampaignCommand>,
    /// The campaign file (TOML; docs/CAMPAIGNS.md).
    #[arg(required = true)]
    pub spec: Option<PathBuf>,
    /// Output folder (summary.json, summary.md, histograms/, failures/, shard.json).
    #[arg(short, long, default_value = "cfbs-campaign")]
    pub out: PathBuf,
    /// Run only shard K of N (missions i with i mod N = K - 1).
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<crate::campaign::Shard>,
    /// Inject a known defect into every mission (repeatable); the summary reports the detection rate.
    #[arg(long = "fault", value_name = "NAME", value_parser = fault_names())]
    pub faults: Vec<Fault>,
    /// Worker threads, 1 to four per core (default: one per core).
    #[arg(long, value_parser = parse_jobs, allow_hyphen_values = true)]
    pub jobs: Option<usize>,
    /// Do not shrink failing missions.
    #[arg(long)]
    pub no_shrink: bool,
    /// Run only N of the file's missions (from --first, else from its first): the campaign
    /// the file would be with `missions = N` (its own digest).
    #[arg(long, value_name = "N")]
    pub missions: Option<u64>,
    /// Start at mission I of the file (the rest of them, or --missions of them): the
    /// campaign the file would be with `first = I` (its own digest).
    #[arg(long, value_name = "I")]
    pub first: Option<u64>,
    /// Continue a campaign killed part way into the same --out (with the same spec, shard,
    /// faults and cfbs): only the missions its journal lacks are run.
    #[arg(long)]
    pub resume: bool,
    /// Write mission N's scenario (with its vehicle and gains) into --out instead of running.
    #[arg(long, value_name = "N")]
    pub extract: Option<u64>,
}

/// A `--jobs` value that is not a thread count this machine can use.
#[derive(Debug, thiserror::Error)]
pub enum JobsError {
    /// Not a whole number.
    #[error("{given:?} is not a whole number of threads: {reason}")]
    Number {
        /// The value given.
        given: String,
        /// Why it does not parse.
        reason: std::num::ParseIntError,
    },
    /// Outside 1 to four per core.
    #[error("{given} threads: give 1 to {most} (four per core on this machine's {cores})")]
    Range {
        /// The count given.
        given: usize,
        /// The most allowed.
        most: usize,
        /// The machine's cores.
        cores: usize,
    },
}

/// `--jobs`: a whole number from 1 to four per core (more threads than that only wait).
fn parse_jobs(s: &str) -> Result<usize, JobsError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let most = 4 * cores;
    match s.trim().parse::<usize>() {
        Ok(n) if (1..=most).contains(&n) => Ok(n),
        Ok(given) => Err(JobsError::Range { given, most, cores }),
        Err(reason) => Err(JobsError::Number {
            given: s.to_string(),
            reason,
        }),
    }
}

/// The campaign subcommands.
#[derive(Debug, Subcommand)]
pub enum CampaignCommand {
    /// Merge shard folders of one campaign into the summary of the whole campaign.
    Merge {
        /// The shard folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder.
        #[arg(short, long)]
        out: PathBuf,
        /// Simulate this many missions of each shard again and refuse a shard whose records
        /// differ (needs --spec).
        #[arg(long, value_name = "K", requires = "spec")]
        audit: Option<usize>,
        /// The campaign file the shards must be of (its digest and mission count), checked
        /// even without --audit.
        #[arg(long, value_name = "FILE")]
        spec: Option<PathBuf>,
        /// Seed of the audit's draw of missions (default: from the clock; printed).
        #[arg(long, value_name = "N", requires = "audit")]
        audit_seed: Option<u64>,
    },
}

/// The demo's trace period (s): its 400 s run's trace.csv is 89 MB at every step, 4.5 MB
/// at this, and its figures are drawn from the run itself whatever the period.
pub const DEMO_TRACE_PERIOD: f64 = 0.2;

/// `--fault`'s values: every fault's name, listed by `--help` and by the error for another.
fn fault_names() -> impl clap::builder::TypedValueParser<Value = Fault> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(Fault::ALL.map(Fault::name)).map(|name| name.parse::<Fault>().expect("a name of Fault::ALL"))
}

/// Runs the CLI on parsed arguments, finding vehicles in `registry`.
pub fn main(registry: &Registry, cli: Cli) -> ExitCode {
    let (parsed, file, out, faults, trace_period) = match cli.command {
        Command::Certify { gains, vehicle, output } => return certify_cmd(registry, &gains, vehicle.as_deref(), &output),
        Command::Check {
            certificate,
            gains,
            vehicle,
            json,
        } => return check_cmd(registry, &certificate, gains.as_deref(), vehicle.as_deref(), json.as_deref()),
        #[cfg(feature = "sos")]
        Command::Sos { problem, json } => return sos_cmd(&problem, json.as_deref()),
        Command::Campaign(args) => return campaign_cmd(registry, args),
        Command::Regress {
            baseline,
            candidate,
            scenarios,
            threshold,
            json,
            vehicle,
        } => {
            return regress_cmd(
                registry,
                (&baseline, &candidate),
                vehicle.as_deref(),
                &scenarios,
                threshold,
                json.as_deref(),
            )
        }
        Command::Run {
            scenario,
            out,
            faults,
            trace_period,
        } => (
            registry.load_scenario(&scenario),
            scenario.display().to_string(),
            out,
            faults,
            trace_period,
        ),
        Command::Demo { out, trace_period } => (
            registry.parse_scenario(DEFAULT_SCENARIO, "<embedded auv_triangle.toml>", Files::Embedded),
            "<embedded auv_triangle.toml>".to_string(),
            out,
            Vec::new(),
            trace_period,
        ),
    };
    let scn = match parsed {
        Ok(s) => s,
        Err(e) => {
            eprintln!("cfbs: bad scenario: {e}");
            return ExitCode::from(2);
        }
    };
    match run_scenario_with(
        &scn,
        &file,
        &faults,
        Some(&out),
        &RunOptions {
            trace_period,
            table: false,
        },
    ) {
        Ok(report) => {
            print_summary(&report, &out);
            ExitCode::from(report.verdict.exit_code())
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

/// Exit code of a campaign: 1 if a mission failed (or a fault went uncaught), 3 if none
/// did but some were not verified, else 0.
fn campaign_exit(s: &crate::campaign::summary::Summary) -> ExitCode {
    // a not-verified faulted run is not caught: exit 1 as for a miss; a fault campaign in
    // which the faults changed no mission tested nothing: not verified
    let code = if let Some(d) = &s.detection {
        if d.affected == 0 {
            3
        } else {
            u8::from(d.caught < d.affected)
        }
    } else if s.verdicts.failed > 0 {
        1
    } else if s.verdicts.not_verified > 0 {
        3
    } else {
        0
    };
    ExitCode::from(code)
}

/// Prints a campaign's summary: its verdicts, its faults' detection, its first failures.
fn print_campaign(s: &crate::campaign::summary::Summary, out: &std::path::Path) {
    let v = &s.verdicts;
    println!(
        "campaign {}: {} missions: {} passed, {} failed, {} not verified -> {}",
        s.name,
        s.missions,
        v.passed,
        v.failed,
        v.not_verified,
        out.display()
    );
    if let Some(d) = &s.detection {
        println!(
            "faults {}: caught in {} of {} missions they changed ({} more not verified); {} unchanged, {} without a passing baseline",
            s.faults.join(", "),
            d.caught,
            d.affected,
            d.not_verified,
            d.unaffected,
            d.baseline_not_passed
        );
        if d.affected == 0 {
            println!(
                "  not verified: the faults changed no mission ({} could not take them, {} ran unchanged, {} had no passing baseline), so nothing was tested",
                d.inapplicable, d.unaffected, d.baseline_not_passed
            );
        }
    }
    for f in s.failures.iter().take(10) {
        println!("  mission {}: {} ({})", f.mission, f.reason, f.shrunk.as_ref().unwrap_or(&f.file));
    }
}

/// A campaign that could not be carried out: exit 2.
fn campaign_failed(e: crate::campaign::CampaignError) -> ExitCode {
    eprintln!("cfbs: {e}");
    ExitCode::from(2)
}

fn campaign_cmd(registry: &Registry, args: CampaignArgs) -> ExitCode {
    use crate::campaign::{self, output, progress, CampaignError};
    if let Some(CampaignCommand::Merge {
        dirs,
        out,
        audit,
        spec,
        audit_seed,
    }) = args.merge
    {
        return merge_cmd(registry, &dirs, &out, spec.as_deref(), audit, audit_seed);
    }
    let Some(path) = args.spec else {
        eprintln!("cfbs: campaign: name a campaign file");
        return ExitCode::from(2);
    };
    let spec = match registry.load_campaign(
        &path,
        crate::registry::Part {
            first: args.first,
            missions: args.missions,
        },
    ) {
        Ok(s) => s,
        Err(error) => {
            return campaign_failed(CampaignError::Spec {
                file: path.display().to_string(),
                error,
            })
        }
    };
    let staging = match crate::report::staging::Staging::begin(&args.out) {
        Ok(s) => s,
        Err(e) => return campaign_failed(e.into()),
    };
    if let Some(index) = args.extract {
        return match spec.extract(staging, index, &args.faults) {
            Ok(file) => {
                println!("mission {index} of {} -> {}", spec.title(), args.out.join(file).display());
                ExitCode::SUCCESS
            }
            Err(e) => campaign_failed(e),
        };
    }
    let opts = campaign::Options {
        shard: args.shard.unwrap_or(campaign::Shard::ALL),
        faults: args.faults,
        jobs: args.jobs,
        shrink: !args.no_shrink,
        progress: progress::Mode::Auto,
        journal: Some(staging.journal_path()),
        resume: args.resume,
    };
    let outcome = match spec.run(&opts) {
        Ok(o) => o,
        Err(e) => return campaign_failed(e),
    };
    if let Err(e) = output::write_campaign(staging, opts.shard, &outcome) {
        return campaign_failed(e);
    }
    print_campaign(&outcome.summary, &args.out);
    println!(
        "  {:.1} s, {:.1} missions/s, {:.3e} checked steps/s{}",
        outcome.seconds,
        outcome.summary.missions as f64 / outcome.seconds.max(1e-9),
        outcome.steps as f64 / outcome.seconds.max(1e-9),
        outcome
            .steal
            .map(|s| format!("; the hypervisor held back {:.0} % of the CPU time meanwhile (steal)", 100.0 * s))
            .unwrap_or_default()
    );
    campaign_exit(&outcome.summary)
}

/// `cfbs campaign merge`: the shards `dirs` into `out`, held to the campaign file `spec`
/// and `audit` of each shard's missions simulated again when given.
fn merge_cmd(
    registry: &Registry,
    dirs: &[std::path::PathBuf],
    out: &std::path::Path,
    spec: Option<&std::path::Path>,
    audit: Option<usize>,
    audit_seed: Option<u64>,
) -> ExitCode {
    use crate::campaign::{output, CampaignError};
    let spec = match spec
        .map(|p| registry.load_campaign(p, crate::registry::Part::default()))
        .transpose()
    {
        Ok(s) => s,
        Err(e) => {
            let file = spec.map(|p| p.display().to_string()).unwrap_or_default();
            return campaign_failed(CampaignError::Spec { file, error: e });
        }
    };
    let seed = audit_seed.unwrap_or_else(|| {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64)
    });
    // with --spec alone the shards are held to its digest and count, none simulated
    let audit = spec.as_ref().map(|s| {
        let k = audit.unwrap_or(0);
        println!(
            "checking the shards against {} and simulating {k} missions of each again (--audit-seed {seed})",
            s.title()
        );
        output::Audit {
            spec: s.as_ref(),
            per_shard: k,
            seed,
        }
    });
    match output::merge_audited(dirs, out, audit) {
        Ok(s) => {
            print_campaign(&s, out);
            campaign_exit(&s)
        }
        Err(e) => campaign_failed(e),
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
        let by = c.covered_by.map(|b| format!(" [judged by {b}]")).unwrap_or_default();
        println!("  {tag} {}{who}{by}: {}", c.name, c.summary);
    }
    println!(
        "  {} switches; {} steps in {:.3} s",
        r.switches.len(),
        r.simulation.steps,
        r.simulation.seconds
    );
    println!("{} -> {}", r.verdict.headline(&r.checks), out.display());
}

/// The gains file at `gains`, with the vehicle file at `vehicle` written into its
/// saturation margins when given.
fn gains_with_vehicle(
    registry: &Registry,
    gains: &std::path::Path,
    vehicle: Option<&std::path::Path>,
) -> Result<crate::certify::Gains, crate::certify::CertifyError> {
    let g = registry.read_gains(gains)?;
    match vehicle {
        Some(v) => registry.with_vehicle(&g, v),
        None => Ok(g),
    }
}

fn certify_cmd(registry: &Registry, gains: &std::path::Path, vehicle: Option<&std::path::Path>, output: &std::path::Path) -> ExitCode {
    let start = std::time::Instant::now();
    // `-o -`: the certificate on standard output, the claims' lines on standard error
    if let Err(e) = json_destination(Some(output)) {
        eprintln!("cfbs: cannot write the certificate: {e}");
        return ExitCode::from(2);
    }
    let cert = match gains_with_vehicle(registry, gains, vehicle) {
        Ok(g) => registry.certify(&g),
        Err(e) => {
            eprintln!("cfbs: bad gains: {e}");
            return ExitCode::from(2);
        }
    };
    if let Err(e) = write_json(output, &cert) {
        eprintln!("cfbs: cannot write {}: {e}", output.display());
        return ExitCode::from(2);
    }
    let say = reader_lines(Some(output));
    for c in &cert.claims {
        say(format!("  {:<9} {}: {}", format!("{:?}", c.verdict).to_uppercase(), c.id, c.detail));
    }
    if vehicle.is_none() {
        let stated = cert
            .gains
            .as_object()
            .into_iter()
            .flatten()
            .filter(|(_, t)| t.get("saturation").is_some_and(|s| s.get("vehicle").is_none()));
        for (system, _) in stated {
            say(format!(
                "  note: [{system}.saturation] states saturation margins, which need the vehicle's model: certify with --vehicle FILE to derive and prove them"
            ));
        }
    }
    let proved = cert.claims.iter().filter(|c| c.verdict == crate::certify::Verdict::Proved).count();
    say(format!(
        "{proved} of {} claims proved in {:.3} s -> {}",
        cert.claims.len(),
        start.elapsed().as_secs_f64(),
        if output.as_os_str() == "-" {
            "standard output".to_string()
        } else {
            output.display().to_string()
        }
    ));
    ExitCode::from(if cert.all_proved() { 0 } else { 1 })
}

fn check_cmd(
    registry: &Registry,
    path: &std::path::Path,
    gains: Option<&std::path::Path>,
    vehicle: Option<&std::path::Path>,
    json: Option<&std::path::Path>,
) -> ExitCode {
    let start = std::time::Instant::now();
    if let Err(e) = json_destination(json) {
        eprintln!("cfbs: cannot write the JSON: {e}");
        return ExitCode::from(2);
    }
    let cert = match crate::input::read_bytes(path)
        .map_err(|e| e.to_string())
        .and_then(|b| crate::certify::read(&b).map_err(|e| e.to_string()))
    {
        Ok(c) => c,
        Err(e) => {
            eprintln!("cfbs: bad certificate: {}: {e}", path.display());
            return ExitCode::from(2);
        }
    };
    let gains = match gains.map(|g| gains_with_vehicle(registry, g, vehicle)) {
        Some(Err(e)) => {
            eprintln!("cfbs: bad gains: {e}");
            return ExitCode::from(2);
        }
        Some(Ok(g)) => Some(g),
        None => None,
    };
    let report = registry.check(&cert, gains.as_ref());
    let say = reader_lines(json);
    for c in &report.claims {
        let o = &c.outcome;
        let figure = |name: &str, x: &Option<crate::kernel::rational::Q>| {
            x.as_ref()
                .map(|r| {
                    format!(
                        " {name} {:.6} ({})",
                        crate::kernel::rational::to_f64(r),
                        crate::kernel::rational::to_string(r)
                    )
                })
                .unwrap_or_default()
        };
        let (rate, gain) = (figure("rate", &o.rate), figure("gamma", &o.gain));
        say(format!("  {:<9} {}{rate}{gain}", format!("{:?}", o.verdict).to_uppercase(), c.id));
        if o.verdict != crate::certify::Verdict::Proved {
            say(format!("            {}", o.detail));
        }
    }
    for p in &report.problems {
        say(format!("  REJECTED  {p}"));
    }
    say(format!(
        "{} of {} claims re-verified exactly as proved, {} problem(s), in {:.3} s; gains SHA-256 {}",
        report.proved(),
        report.claims.len(),
        report.problems.len(),
        start.elapsed().as_secs_f64(),
        cert.gains_sha256
    ));
    if let Some(out) = json {
        if let Err(e) = write_json(
            out,
            &crate::certify::check_json(&path.display().to_string(), &cert.gains_sha256, &report),
        ) {
            eprintln!("cfbs: cannot write {}: {e}", out.display());
            return ExitCode::from(2);
        }
    }
    ExitCode::from(if report.passed() { 0 } else { 1 })
}

fn regress_cmd(
    registry: &Registry,
    (baseline, candidate): (&std::path::Path, &std::path::Path),
    vehicle: Option<&std::path::Path>,
    scenarios: &std::path::Path,
    threshold: f64,
    json: Option<&std::path::Path>,
) -> ExitCode {
    if !(threshold.is_finite() && threshold >= 0.0) {
        eprintln!("cfbs: --threshold must be a finite number >= 0, got {threshold}");
        return ExitCode::from(2);
    }
    if let Some(path) = json {
        if let Err(e) = crate::report::check_destination(path) {
            eprintln!("cfbs: cannot write the comparison: {e}");
            return ExitCode::from(2);
        }
    }
    let t = crate::regress::Thresholds {
        relative: threshold,
        ..Default::default()
    };
    let mut progress = |k: usize, n: usize, name: &str| eprintln!("regress: scenario {k}/{n}: {name}, with each gain set");
    match crate::regress::regress_with(registry, (baseline, candidate), vehicle, scenarios, t, &mut progress) {
        Err(e) => {
            eprintln!("cfbs: bad input: {e}");
            ExitCode::from(2)
        }
        Ok(r) => {
            print!("{}", r.markdown());
            if let Some(path) = json {
                let bytes = serde_json::to_vec_pretty(&r).unwrap_or_default();
                if let Err(e) = crate::report::write_atomic(path, &bytes) {
                    eprintln!("cfbs: cannot write {}: {e}", path.display());
                    return ExitCode::from(2);
                }
            }
            if r.regressed {
                ExitCode::from(1)
            } else if !r.uncompared.is_empty() {
                // nothing regressed among what could be compared, but not everything could
                eprintln!("cfbs: regress: {} scenario(s) could not be compared", r.uncompared.len());
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            }
        }
    }
}

#[cfg(feature = "sos")]
fn sos_cmd(path: &std::path::Path, json: Option<&std::path::Path>) -> ExitCode {
    if let Err(e) = json_destination(json) {
        eprintln!("cfbs: cannot write the JSON: {e}");
        return ExitCode::from(2);
    }
    let parsed = crate::input::read_text(path)
        .map_err(|e| format!("cannot read: {e}"))
        .and_then(|t| crate::sos::parse(&t).map_err(|e| format!("{}: {}", e.field, e.reason)));
    let (problem, field) = match parsed {
        Ok(p) => p,
        Err(e) => {
            eprintln!("cfbs: bad problem: {}: {e}", path.display());
            return ExitCode::from(2);
        }
    };
    let start = std::time::Instant::now();
    let r = crate::sos::solve(&problem, &field);
    let say = reader_lines(json);
    if let Some(v) = &r.v {
        say(format!("V = {v}"));
    }
    say(r.detail.clone());
    if r.proved {
        say(r.conclusion.clone());
    }
    say(format!(
        "{} ({} SDP solves, Gram bases {} and {}, {:.3} s)",
        if r.proved {
            "PROVED: V is a Lyapunov function (exact rational certificate)"
        } else {
            "NOT PROVED"
        },
        r.solves,
        r.gram_sizes.0,
        r.gram_sizes.1,
        start.elapsed().as_secs_f64()
    ));
    if let Some(out) = json {
        if let Err(e) = write_json(out, &r.to_json(&path.display().to_string())) {
            eprintln!("cfbs: cannot write {}: {e}", out.display());
            return ExitCode::from(2);
        }
    }
    ExitCode::from(if r.proved { 0 } else { 1 })
}

/// Refuses a JSON output file that cannot be written, before the work (`-` is standard
/// output).
fn json_destination(json: Option<&std::path::Path>) -> Result<(), crate::report::OutputError> {
    match json.filter(|p| p.as_os_str() != "-") {
        Some(out) => crate::report::check_destination(out),
        None => Ok(()),
    }
}

/// Where a command's lines for a reader go: standard output, or standard error when its
/// JSON output goes to standard output.
fn reader_lines(json: Option<&std::path::Path>) -> impl Fn(String) {
    let to_stderr = json.is_some_and(|p| p.as_os_str() == "-");
    move |line: String| {
        if to_stderr {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    }
}

/// Writes `v` as pretty JSON to `out`, in one step; to standard output (with a final
/// newline) when `out` is `-`.
fn write_json<T: serde::Serialize>(out: &std::path::Path, v: &T) -> std::io::Result<()> {
    let text = serde_json::to_vec_pretty(v)?;
    if out.as_os_str() == "-" {
        use std::io::Write;
        let mut o = std::io::stdout().lock();
        o.write_all(&text).and_then(|()| o.write_all(b"\n")).and_then(|()| o.flush())
    } else {
        crate::report::write_atomic(out, &text)
    }
}
