//! The vehicles a `cfbs` binary knows, and everything that finds a vehicle by name: a
//! scenario or campaign file by its `example`, a gains file by its tables, a certificate
//! by its systems. Nothing below this layer looks a vehicle up; the engines take the
//! vehicle (or its derivations) they work on. A downstream crate builds its own
//! [`Registry`] ([`Registry::builtin`] plus its vehicles) and hands it to [`crate::cli::main`].

use crate::campaign::Campaign;
use crate::certify::{self, Certificate, CertifyError, CheckReport, Gains};
use crate::kernel::system::Derivation;
use crate::scenario::{from_toml, FieldError, Files, ScenarioError};
use crate::vehicle::scenario::Scenario;
use crate::vehicle::Vehicle;
use std::path::Path;

/// Which of a campaign file's missions to run (`--first`, `--missions`): the missions
/// `first..first + missions`; all of the file's by default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Part {
    /// The first mission to run (default: the file's first).
    pub first: Option<u64>,
    /// How many (default: the rest of the file's).
    pub missions: Option<u64>,
}

/// A set of vehicles, each found by its scenarios' `example`.
#[derive(Clone)]
pub struct Registry {
    vehicles: Vec<&'static dyn Vehicle>,
}

/// Two vehicles of one registry answer to the same `example`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("two vehicles say example = \"{0}\": a registry holds one vehicle per example")]
pub struct DuplicateExample(pub &'static str);

impl std::fmt::Debug for Registry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.examples()).finish()
    }
}

impl Registry {
    /// No vehicle.
    pub fn empty() -> Self {
        Self { vehicles: Vec::new() }
    }

    /// The vehicles cfbs ships. Adding one: its folder under `src/vehicles`, its `pub mod`
    /// line in `src/vehicles/mod.rs`, and its line here.
    pub fn builtin() -> Self {
        Self {
            vehicles: vec![
                &crate::vehicles::second_order::SecondOrder, // the second-order example (ch. 2)
                &crate::vehicles::yaw::Yaw,                  // the yaw example (ch. 1)
                &crate::vehicles::auv::Auv,                  // the hull-inspection AUV (chs. 3-5)
                &crate::vehicles::bluerov2::BlueRov2,        // the BlueROV2 Heavy
                &crate::vehicles::remus100::Remus100,        // the REMUS 100
            ],
        }
    }

    /// These vehicles and `v`, refused when one of them already answers to its `example`.
    pub fn with(mut self, v: &'static dyn Vehicle) -> Result<Self, DuplicateExample> {
        if self.find(v.example()).is_some() {
            return Err(DuplicateExample(v.example()));
        }
        self.vehicles.push(v);
        Ok(self)
    }

    /// The vehicles, in the order they were added.
    pub fn vehicles(&self) -> &[&'static dyn Vehicle] {
        &self.vehicles
    }

    /// The vehicle whose scenarios say `example = example`.
    pub fn find(&self, example: &str) -> Option<&'static dyn Vehicle> {
        self.vehicles.iter().copied().find(|v| v.example() == example)
    }

    /// The `example` values, for messages.
    pub fn examples(&self) -> Vec<&'static str> {
        self.vehicles.iter().map(|v| v.example()).collect()
    }

    /// Every vehicle's gains derivations: what `cfbs certify` and `cfbs check` read gains
    /// files and certificates with.
    pub fn derivations(&self) -> Vec<&'static dyn Derivation> {
        self.vehicles.iter().flat_map(|v| v.derivations()).collect()
    }

    /// The examples quoted and joined, for messages.
    fn known(&self) -> String {
        self.examples().iter().map(|e| format!("\"{e}\"")).collect::<Vec<_>>().join(", ")
    }

    /// Reads and checks the scenario at `path`, its referenced files relative to its folder.
    pub fn load_scenario(&self, path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = crate::input::read_text(path).map_err(|e| ScenarioError {
            file: file.clone(),
            field: "(file)".into(),
            reason: format!("cannot read the scenario: {e}"),
        })?;
        self.parse_scenario(&text, &file, Files::Folder(folder_of(path)))
    }

    /// Parses scenario `text` (`file` names it in errors), reading referenced files from
    /// `files`: its `example` says which vehicle reads it.
    pub fn parse_scenario(&self, text: &str, file: &str, files: Files<'_>) -> Result<Scenario, ScenarioError> {
        let at = |e: FieldError| ScenarioError {
            file: file.to_string(),
            field: e.field,
            reason: e.reason,
        };
        let table: toml::Table = from_toml(text).map_err(at)?;
        let example = table
            .get("example")
            .and_then(|v| v.as_str())
            .ok_or_else(|| FieldError::new("example", format!("missing: say which vehicle ({})", self.known())))
            .map_err(at)?;
        let vehicle = self
            .find(example)
            .ok_or_else(|| {
                FieldError::new(
                    "example",
                    format!("unknown example \"{example}\" (expected one of {})", self.known()),
                )
            })
            .map_err(at)?;
        vehicle.scenario(text, files).map(Scenario::new).map_err(at)
    }

    /// Reads the campaign file at `path` (its files relative to its folder), keeping only
    /// `part` of the file's missions (`--first`, `--missions`): the campaign the file would
    /// be with `first = I` and `missions = N`, a campaign of its own (its digest is of that
    /// text, so its shards merge with each other, never with the whole file's).
    pub fn load_campaign(&self, path: &Path, part: Part) -> Result<Box<dyn Campaign>, FieldError> {
        let mut text = crate::input::read_text(path)
            .map_err(|e| FieldError::new("(file)", format!("cannot read the campaign {}: {e}", path.display())))?;
        if part != Part::default() {
            let mut table: toml::Table = from_toml(&text)?;
            let number = |key: &str| table.get(key).and_then(|v| v.as_integer()).unwrap_or(0).max(0) as u64;
            let file = crate::campaign::shard::Span {
                first: number("first"),
                count: number("missions"),
            };
            let first = part.first.unwrap_or(file.first);
            if !file.indices().contains(&first) {
                return Err(FieldError::new(
                    "--first",
                    format!("mission {first}: the file has {}", file.describe()),
                ));
            }
            let rest = file.first + file.count - first;
            let n = part.missions.unwrap_or(rest);
            if n == 0 || n > rest {
                return Err(FieldError::new(
                    "--missions",
                    format!("{n}: give 1 to the file's {rest} missions from mission {first}"),
                ));
            }
            if part.first.is_some() {
                table.insert("first".into(), toml::Value::Integer(first as i64));
            }
            table.insert("missions".into(), toml::Value::Integer(n as i64));
            text = toml::to_string(&table).map_err(|e| FieldError::new("--missions", e.to_string()))?;
        }
        self.parse_campaign(&text, Files::Folder(folder_of(path)))
    }

    /// Reads campaign `text`, its files from `files`: its `example` (default `"auv"`) names
    /// the vehicle whose campaign generator reads the rest.
    pub fn parse_campaign(&self, text: &str, files: Files<'_>) -> Result<Box<dyn Campaign>, FieldError> {
        let table: toml::Table = from_toml(text)?;
        let example = match table.get("example") {
            None => "auv",
            Some(v) => v
                .as_str()
                .ok_or_else(|| FieldError::new("example", "must be a vehicle's name (a string)"))?,
        };
        let vehicle = self.find(example).ok_or_else(|| {
            FieldError::new(
                "example",
                format!("unknown vehicle \"{example}\" (expected one of {})", self.examples().join(", ")),
            )
        })?;
        vehicle.campaign(text, files).unwrap_or_else(|| {
            Err(FieldError::new(
                "example",
                format!("the {example} vehicle has no campaign generator"),
            ))
        })
    }

    /// Reads a gains file's text with every vehicle's derivations: a table no vehicle
    /// reads is refused by name.
    pub fn parse_gains(&self, text: &str) -> Result<Gains, crate::kernel::FieldError> {
        certify::parse_gains(text, &self.derivations())
    }

    /// Reads the gains file at `path` ([`Registry::parse_gains`]).
    pub fn read_gains(&self, path: &Path) -> Result<Gains, CertifyError> {
        certify::read_gains(path, &self.derivations())
    }

    /// The gains `g` with the vehicle file at `path` written into their saturation margins'
    /// table ([`certify::with_vehicle`]).
    pub fn with_vehicle(&self, g: &Gains, path: &Path) -> Result<Gains, CertifyError> {
        certify::with_vehicle(g, path, &self.derivations())
    }

    /// Reads the gains file at `path` and certifies it, with the claims proved through the
    /// code of every vehicle that has a table there ([`Vehicle::code_proofs`]).
    pub fn certify_file(&self, path: &Path) -> Result<Certificate, CertifyError> {
        let g = self.read_gains(path)?;
        Ok(self.certify(&g))
    }

    /// Certifies gains read by [`Registry::read_gains`], with the claims proved through the
    /// code of every vehicle that has a table there.
    pub fn certify(&self, g: &Gains) -> Certificate {
        let proofs = self.code_proofs(&g.canonical);
        let code = |system: &str, behavior: &str| {
            proofs
                .iter()
                .find(|c| c.system == system && c.behavior == behavior)
                .and_then(crate::vehicle::CodeClaimProof::evidence)
        };
        certify::certify_with_code(&g.canonical, &g.systems, &g.margins, &code)
    }

    /// Every vehicle's proofs through the code under the gains `canonical` (canonical form).
    fn code_proofs(&self, canonical: &serde_json::Value) -> Vec<crate::vehicle::CodeClaimProof> {
        let text = crate::gains::canonical_text(canonical);
        self.vehicles.iter().flat_map(|v| v.code_proofs(&text)).collect()
    }

    /// Re-checks a certificate with every vehicle's derivations, against the gains file
    /// `gains` when given; and, for each behavior a vehicle proves through its code, runs
    /// that code again: the certificate must hold its code claims, with the evidence the
    /// code gives (the kernel checks the evidence; only the code can say it is the code's).
    pub fn check(&self, cert: &Certificate, gains: Option<&Gains>) -> CheckReport {
        let mut report = certify::check_with(cert, gains.map(|g| &g.canonical), &self.derivations());
        if !report.problems.is_empty() {
            return report;
        }
        for c in self.code_proofs(&cert.gains) {
            let Some(ev) = c.evidence() else { continue };
            let want = ev.to_json();
            for kind in [
                crate::kernel::claim::ClaimKind::CodeStructure,
                crate::kernel::claim::ClaimKind::CodeIdentity,
            ] {
                let id = format!("{}/{}/{}", c.system, c.behavior, kind.name());
                let reason = match cert.claim(&id) {
                    None => "missing: the vehicle's code proves it (cfbs certify writes it)".to_string(),
                    Some(r) if r.evidence != want => "the evidence is not what the vehicle's code gives at its proof points".to_string(),
                    Some(_) => continue,
                };
                report.problems.push(crate::kernel::certificate::Problem { at: id, reason });
            }
        }
        report
    }
}

/// The folder a file's referenced files are read from: its own (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."))
}
