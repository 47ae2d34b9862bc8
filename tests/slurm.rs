//! Campaigns on a real Slurm cluster: a single-node cluster started on this machine by
//! `.ci/slurm-cluster` (slurmctld and slurmd on localhost, munge with a fresh key), a campaign
//! submitted by `examples/slurm/submit` as a job array of four shards and a merge job that
//! waits for them, and the merged result compared with the same campaign run unsharded.
//! Needs slurm-wlm and munge (`.ci/setup` installs them) and root; where they are missing the
//! test says so and stops, except under CI (`CI` set), where it fails.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn bash(args: &[&str], envs: &[(&str, &str)]) -> std::process::Output {
    let mut c = Command::new("bash");
    c.args(args);
    for (k, v) in envs {
        c.env(k, v);
    }
    c.output().expect("bash runs")
}

/// Why this machine cannot start a cluster, if it cannot.
fn missing() -> Option<String> {
    let have = |p: &str| {
        Command::new("sh")
            .args(["-c", &format!("command -v {p}")])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if let Some(p) = ["slurmctld", "slurmd", "sbatch", "squeue", "munged"].into_iter().find(|p| !have(p)) {
        return Some(format!("{p} is not installed (bash .ci/setup installs slurm-wlm and munge)"));
    }
    let uid = Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    (uid.as_deref().ok() != Some("0")).then(|| "slurmd must run as root".to_string())
}

/// Stops the cluster (its daemons find their pid files in `cluster`), then removes the
/// test's folder `root`, however the test ends.
struct Cluster {
    root: PathBuf,
    cluster: PathBuf,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        bash(&[".ci/slurm-cluster", "stop", self.cluster.to_str().unwrap()], &[]);
        let _ = std::fs::remove_dir_all(&self.root);
    }
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_campaign_runs_as_a_slurm_job_array_and_merges_to_the_unsharded_result() {
    if let Some(why) = missing() {
        assert!(std::env::var_os("CI").is_none(), "the Slurm integration test cannot run: {why}");
        eprintln!("skipped: {why}");
        return;
    }
    let pid = std::process::id();
    let root = std::env::temp_dir().join(format!("cfbs-slurm-{pid}"));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let cluster = root.join("cluster");
    let port = (20000 + 2 * (pid % 20000)).to_string();
    let started = bash(&[".ci/slurm-cluster", "start", cluster.to_str().unwrap(), &port], &[]);
    let _guard = Cluster {
        root: root.clone(),
        cluster: cluster.clone(),
    };
    assert!(
        started.status.success(),
        "the cluster did not start: {}",
        String::from_utf8_lossy(&started.stderr)
    );
    // a short campaign of 12 missions, its files by absolute path
    let here = std::env::current_dir().unwrap().join("scenarios");
    let text = read(Path::new("scenarios/campaigns/auv_random.toml"))
        .replace("missions = 200", "missions = 12")
        .replace("t_end = 150.0", "t_end = 40.0")
        .replace("\"../", &format!("\"{}/", here.display()));
    let spec = root.join("campaign.toml");
    std::fs::write(&spec, text).unwrap();
    let (shards, merged, whole) = (root.join("shards"), root.join("merged"), root.join("whole"));
    let conf = cluster.join("slurm.conf");
    let env = [("SLURM_CONF", conf.to_str().unwrap()), ("CFBS", env!("CARGO_BIN_EXE_cfbs"))];
    let submitted = bash(
        &[
            "examples/slurm/submit",
            spec.to_str().unwrap(),
            "4",
            shards.to_str().unwrap(),
            merged.to_str().unwrap(),
        ],
        &env,
    );
    assert!(submitted.status.success(), "sbatch: {}", String::from_utf8_lossy(&submitted.stderr));
    let merge_job = String::from_utf8_lossy(&submitted.stdout).trim().to_string();
    assert!(!merge_job.is_empty(), "no merge job id");
    // wait until the queue is empty (the merge runs last)
    let start = Instant::now();
    loop {
        // job, state and reason of each queued job
        let q = Command::new("squeue")
            .args(["--noheader", "--format=%i %T %r"])
            .env("SLURM_CONF", &conf)
            .output()
            .unwrap();
        let queue = String::from_utf8_lossy(&q.stdout).to_string();
        if q.status.success() && queue.trim().is_empty() {
            break;
        }
        assert!(
            !queue.contains("DependencyNeverSatisfied"),
            "a shard task failed, so the merge cannot run: {queue}; task logs: {}",
            (1..=4)
                .map(|k| std::fs::read_to_string(root.join(format!("shards.logs/shard-{k}.log"))).unwrap_or_default())
                .collect::<Vec<_>>()
                .join("\n")
        );
        assert!(
            start.elapsed() < Duration::from_secs(600),
            "the jobs did not finish in 10 min: {queue}"
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    let logs = root.join("shards.logs");
    let log = |name: &str| std::fs::read_to_string(logs.join(name)).unwrap_or_default();
    assert!(
        merged.join("summary.json").exists(),
        "no merged summary; merge log: {}; task 1 log: {}",
        log("merge.log"),
        log("shard-1.log")
    );
    // four shards ran, each its own slice
    for k in 1..=4 {
        let shard: serde_json::Value = serde_json::from_str(&read(&shards.join(format!("{k}/shard.json")))).unwrap();
        assert_eq!(shard["shards"], serde_json::json!([{"index": k, "of": 4}]), "shard {k}: {shard}");
    }
    // the same campaign unsharded, on this machine
    let out = Command::new(env!("CARGO_BIN_EXE_cfbs"))
        .args(["campaign", spec.to_str().unwrap(), "--out", whole.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        matches!(out.status.code(), Some(0) | Some(1) | Some(3)),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(read(&merged.join("missions.jsonl")), read(&whole.join("missions.jsonl")));
    let verdicts = |d: &Path| serde_json::from_str::<serde_json::Value>(&read(&d.join("summary.json"))).unwrap()["verdicts"].clone();
    assert_eq!(verdicts(&merged), verdicts(&whole));
    assert_eq!(read(&merged.join("summary.md")), read(&whole.join("summary.md")));
}

/// The Kubernetes Indexed Job runs the same binary with the same arguments as the Slurm
/// array task, its shard from the completion index (0-based, hence + 1); every flag they
/// pass is one `cfbs campaign` takes.
#[test]
fn the_kubernetes_job_and_the_slurm_task_run_the_same_command() {
    let slurm = read(Path::new("examples/slurm/campaign.sbatch"));
    let k8s = read(Path::new("examples/kubernetes/campaign-job.yaml"));
    assert!(slurm.contains("\"${CFBS:-cfbs}\" campaign \"$spec\" --out"), "{slurm}");
    assert!(k8s.contains("- cfbs campaign /campaign/campaign.toml"), "{k8s}");
    assert!(
        slurm.contains("--shard \"$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT\""),
        "{slurm}"
    );
    assert!(k8s.contains("--shard $((JOB_COMPLETION_INDEX + 1))/16"), "{k8s}");
    assert!(k8s.contains("completions: 16") && k8s.contains("completionMode: Indexed"), "{k8s}");
    let help = Command::new(env!("CARGO_BIN_EXE_cfbs"))
        .args(["campaign", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&help.stdout);
    for flag in ["--out", "--shard", "--jobs", "--resume"] {
        assert!(slurm.contains(flag) && k8s.contains(flag), "{flag} in both");
        assert!(help.contains(flag), "cfbs campaign takes {flag}: {help}");
    }
    let merge = read(Path::new("examples/slurm/merge.sbatch"));
    assert!(merge.contains("campaign merge \"$shards\"/* --out \"$out\""), "{merge}");
    assert!(k8s.contains("cfbs campaign merge /results/shard-* --out"), "{k8s}");
}
