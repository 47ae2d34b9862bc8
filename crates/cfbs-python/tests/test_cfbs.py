"""The Python package: each function, bad input, and certificates between Python and the
command line."""

import csv
import json
import subprocess
import sys
import threading
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

import cfbs

PAPER = "scenarios/second_order_paper.toml"
GAINS = "scenarios/gains/paper.toml"


# ---------------------------------------------------------------------------- run


def test_a_run_gives_its_verdict_checks_switches_and_trace():
    r = cfbs.run(PAPER)
    assert r.verdict == "passed" and r.passed and r.exit_code == 0
    names = {c.name for c in r.checks}
    assert {"lyapunov_derivative", "switching_nonincreasing", "no_zeno", "identity_proof"} <= names
    assert all(c.status == "passed" for c in r.checks)
    deriv = r.check_named("lyapunov_derivative", "B1")[0]
    assert deriv.figures["max_relative_residual"] < 1e-9 and deriv.figures["samples"] > 1000
    assert [s.t for s in r.switches] == [10.0, 20.0, 30.0, 40.0, 50.0]
    t = r.trace["t"]
    assert t.dtype == np.float64 and t[0] == 0.0 and abs(t[-1] - 60.0) < 1e-9
    assert np.all(np.diff(t) >= 0)  # a switch has its row on both sides
    assert all(a.shape == t.shape for a in r.trace.values())
    assert len(r.behavior) == len(t) and set(r.behavior) == {"B1", "B2"}
    assert {"x1", "x2", "V_B1", "V_B2"} <= set(r.trace)


def test_the_trace_is_the_csv_the_command_line_writes(tmp_path):
    r = cfbs.run(PAPER, trace_period=0.1, out=tmp_path / "run")
    with open(tmp_path / "run" / "trace.csv") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    assert header[0] == "t" and header[1] == "behavior"
    assert len(rows) == len(r.trace["t"])
    for k, name in enumerate(header):
        if name == "behavior":
            assert [row[k] for row in rows] == list(r.behavior)
        else:
            np.testing.assert_array_equal(np.array([float(row[k]) for row in rows]), r.trace[name])
    assert (tmp_path / "run" / "report.html").is_file()
    assert json.loads((tmp_path / "run" / "report.json").read_text())["verdict"] == "passed"


def test_the_trace_as_a_data_frame():
    pd = pytest.importorskip("pandas")
    r = cfbs.run(PAPER, trace_period=1.0)
    df = r.frame()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns[:3]) == ["t", "behavior", "segment"]
    assert len(df) == len(r.trace["t"]) and (df["x1"].to_numpy() == r.trace["x1"]).all()


def test_a_scenario_from_a_dict_with_the_built_in_files_or_a_folder():
    mission = {
        "example": "auv",
        "t_end": 30.0,
        "dt": 0.01,
        "vehicle": "vehicles/cetus2.toml",
        "gains": "gains/paper.toml",
        "initial": {"integral_errors": [0.02, 0.02, 0.005, 0.005, 0.005]},
        "segment": [{"behavior": "B2", "duration": 30.0, "depth": 1.5, "attitude_deg": [0.0, 0.0, 45.0]}],
    }
    built_in = cfbs.run(mission, trace_period=1.0)
    from_folder = cfbs.run(mission, trace_period=1.0, base="scenarios")
    assert built_in.verdict == from_folder.verdict == "passed"
    np.testing.assert_array_equal(built_in.trace["V_B2"], from_folder.trace["V_B2"])
    assert abs(np.degrees(built_in.trace["psi"][-1]) - 45.0) < 1.0  # the trace is in radians


def test_the_remus100_survey_flies_from_a_dict_and_its_certificate_checks():
    import tomllib

    survey = tomllib.loads(Path("scenarios/remus100_survey.toml").read_text())
    r = cfbs.run(survey, trace_period=5.0)
    assert r.verdict == "passed" and r.exit_code == 0
    assert [s.to_behavior for s in r.switches] == ["turn", "line", "turn", "line"]
    assert abs(r.trace["z"][-1] - 8.0) < 0.1 and "delta_r" in r.trace
    cert = cfbs.certify("scenarios/gains/remus100.toml")
    checked = cfbs.check(cert, gains="scenarios/gains/remus100.toml")
    assert checked.passed and checked.proved == 18 and not checked.problems


def test_a_fault_fails_as_a_result_not_an_exception():
    r = cfbs.run(PAPER, faults=["drop-backstepping"])
    assert r.verdict == "failed" and r.exit_code == 1
    assert r.failed_checks() and "drop-backstepping" in r.report["faults"]


def test_the_run_releases_the_gil():
    counted = []
    done = threading.Event()

    def fly():
        cfbs.run("scenarios/auv_b2_attitude.toml", trace_period=1.0)
        done.set()

    worker = threading.Thread(target=fly)
    start = time.perf_counter()
    worker.start()
    n = 0
    while not done.is_set():
        n += 1
    worker.join()
    counted.append(n)
    # the main thread kept running while cfbs simulated (about a second)
    assert time.perf_counter() - start > 0.1 and counted[0] > 10_000, counted


# ---------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "call, file, field, reason",
    [
        (lambda: cfbs.run("scenarios/no_such.toml"), "scenarios/no_such.toml", "(file)", "cannot read"),
        (lambda: cfbs.run(PAPER, faults=["no-such-fault"]), "(faults)", "faults", "no-such-fault"),
        (lambda: cfbs.run(PAPER, trace_period=float("nan")), PAPER, "--trace-period", "finite"),
        (
            lambda: cfbs.run({"example": "auv", "t_end": 10.0, "dt": 0.01, "vehicle": "vehicles/cetus2.toml",
                              "gains": "gains/paper.toml",
                              "segment": [{"behavior": "B2", "duration": 10.0, "depth": -1.5,
                                           "attitude_deg": [0.0, 0.0, 0.0]}]}),
            "<dict>", "segment[0].depth", "above the water surface",
        ),
        (lambda: cfbs.run({"example": "auv", "t_end": None}), "<dict>", "(dict)", "TOML"),
        (lambda: cfbs.run({"example": "boat"}), "<dict>", "example", "unknown example"),
        (lambda: cfbs.certify("scenarios/gains/missing.toml"), "scenarios/gains/missing.toml", "(file)", "cannot read"),
        (lambda: cfbs.certify({"auv": {"k_ne": -1.0}}), "<gains dict>", "auv", ""),
        (lambda: cfbs.check({"format": 1}), "<dict>", "", ""),
        (lambda: cfbs.sos({"variables": ["x"]}), "<dict>", "", ""),
        (lambda: cfbs.campaign("scenarios/campaigns/auv_random.toml", missions=0), "", "--missions", "give 1"),
        (lambda: cfbs.campaign("scenarios/campaigns/auv_random.toml", missions=1, jobs=0), "(jobs)", "jobs", "give 1"),
    ],
)
def test_bad_input_raises_input_error_naming_file_field_and_reason(call, file, field, reason):
    with pytest.raises(cfbs.InputError) as e:
        call()
    err = e.value
    assert isinstance(err, ValueError)
    assert file in err.file and field in err.field and reason in err.reason, (err.file, err.field, err.reason)
    assert err.reason and err.field


def test_a_hostile_dict_is_refused_not_crashed():
    deep = current = {}
    for _ in range(500):
        current["segment"] = {}
        current = current["segment"]
    for scenario in [deep, {"example": "auv", "t_end": 1e308, "dt": 1e-308}, {"example": ["auv"]}]:
        with pytest.raises(cfbs.InputError):
            cfbs.run(scenario)


# ------------------------------------------------------------------- certificates


def test_a_certificate_made_in_python_checks_with_the_command_line(tmp_path, cli):
    cert = cfbs.certify(GAINS)
    assert cert.all_proved and len(cert.claims) == 46
    path = tmp_path / "cert.json"
    cert.write(path)
    r = subprocess.run([cli, "check", str(path), "--gains", GAINS], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "46 of 46 claims re-verified exactly as proved" in r.stdout


def test_a_certificate_of_the_command_line_loads_with_the_same_exact_numbers(tmp_path, cli):
    path = tmp_path / "cli.json"
    r = subprocess.run([cli, "certify", GAINS, "-o", str(path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    loaded = cfbs.load_certificate(path)
    made = cfbs.certify(GAINS)
    assert loaded.gains_sha256 == made.gains_sha256
    assert [c.id for c in loaded.claims] == [c.id for c in made.claims]
    for a, b in zip(loaded.claims, made.claims):
        assert a.derived == b.derived, a.id
    # the bytes round trip: what Python writes is what the command line wrote
    loaded.write(tmp_path / "again.json")
    assert (tmp_path / "again.json").read_bytes() == path.read_bytes()
    rate = loaded.claim("second_order/B1/error-rate").derived
    assert all(isinstance(x, Fraction) for row in rate["a"] for x in row)
    assert loaded.claim("second_order/B1/error-rate").derived_float["a"][1][2] == -0.1


def test_check_gives_exact_rates_and_gains_and_catches_a_tampered_certificate():
    cert = cfbs.certify(GAINS)
    ok = cfbs.check(cert, gains=GAINS)
    assert ok.passed and ok.proved == 46 and not ok.problems
    b1 = next(c for c in ok.claims if c.id == "second_order/B1/dissipation")
    assert isinstance(b1.rate, Fraction) and isinstance(b1.gamma, Fraction)
    assert abs(float(b1.rate) - b1.rate_float) < 1e-12 and b1.gamma_float > 0
    # a rate claimed faster than the gains give
    doc = json.loads(cert.text)
    claim = next(c for c in doc["claims"] if c["id"] == "second_order/B1/error-rate")
    claim["evidence"]["alpha"] = "1"
    tampered = cfbs.check(doc)
    assert not tampered.passed
    assert any(c.id == "second_order/B1/error-rate" and c.verdict != "proved" for c in tampered.claims) or tampered.problems


def test_certify_and_check_from_dicts():
    import tomllib

    gains = tomllib.loads(Path(GAINS).read_text())
    from_dict = cfbs.certify(gains)
    from_file = cfbs.certify(GAINS)
    # the same canonical gains, so the same certificate
    assert from_dict.gains_sha256 == from_file.gains_sha256
    assert [c.derived for c in from_dict.claims] == [c.derived for c in from_file.claims]
    assert cfbs.check(from_dict, gains=gains).passed
    # a gain changed in the dict changes what is certified
    gains["second_order"]["b1"]["k1"] = 2.0
    changed = cfbs.certify(gains)
    assert changed.gains_sha256 != from_file.gains_sha256
    assert not cfbs.check(from_file, gains=gains).passed


def test_the_bluerov2_saturation_margins_are_certified_with_its_vehicle():
    gains, vehicle = "scenarios/gains/bluerov2.toml", "scenarios/vehicles/bluerov2_heavy.toml"
    cert = cfbs.certify(gains, vehicle=vehicle)
    margins = [c for c in cert.claims if c.kind == "saturation-margin"]
    assert [c.verdict for c in margins] == ["proved", "proved"]
    assert cfbs.check(cert, gains=gains, vehicle=vehicle).passed
    # without the vehicle the gains are other gains, and there are no margins
    assert not cfbs.check(cert, gains=gains).passed
    assert not [c for c in cfbs.certify(gains).claims if c.kind == "saturation-margin"]
    with pytest.raises(cfbs.InputError):
        cfbs.certify(gains, vehicle="scenarios/vehicles/no_such_vehicle.toml")


# ----------------------------------------------------- regress, campaign, sos


def test_regress_flags_a_gain_change(tmp_path):
    folder = tmp_path / "scenarios"
    (folder / "vehicles").mkdir(parents=True)
    (folder / "gains").mkdir()
    (folder / "vehicles" / "cetus2.toml").write_text(Path("scenarios/vehicles/cetus2.toml").read_text())
    (folder / "auv_b2_attitude.toml").write_text(Path("scenarios/auv_b2_attitude.toml").read_text())
    base = Path(GAINS).read_text()
    (folder / "gains" / "paper.toml").write_text(base)
    candidate = tmp_path / "candidate.toml"
    candidate.write_text(base.replace("k_att = [1.0, 1.0, 1.0]", "k_att = [0.3, 0.3, 0.3]", 1))
    same = cfbs.regress(folder / "gains" / "paper.toml", folder / "gains" / "paper.toml", folder)
    assert same["regressed"] is False
    worse = cfbs.regress(folder / "gains" / "paper.toml", candidate, folder)
    assert worse["regressed"] is True


def test_a_campaign_reports_its_progress_and_summary(tmp_path):
    seen = []
    summary = cfbs.campaign(
        "scenarios/campaigns/bluerov2_random.toml",
        missions=4,
        jobs=2,
        shrink=False,
        out=tmp_path / "campaign",
        progress=lambda done, total: seen.append((done, total)),
    )
    assert summary["missions"] == 4
    v = summary["verdicts"]
    assert v["passed"] + v["failed"] + v["not_verified"] == 4
    assert sorted(seen) == [(k, 4) for k in range(1, 5)]
    assert (tmp_path / "campaign" / "summary.json").is_file()
    assert json.loads((tmp_path / "campaign" / "summary.json").read_text())["missions"] == 4


def test_sos_proves_a_stable_system_and_not_an_unstable_one():
    r = cfbs.sos("scenarios/sos/stable_cubic.toml")
    assert r["proved"] is True and r["v"]
    assert cfbs.sos("scenarios/sos/unstable.toml")["proved"] is False


# ------------------------------------------------------------------- the example


def test_the_gain_sweep_example_writes_its_figure(tmp_path):
    out = tmp_path / "sweep.png"
    script = Path(__file__).resolve().parents[1] / "examples" / "gain_sweep.py"
    r = subprocess.run(
        [sys.executable, str(script), "--values", "0.15", "0.25", "--out", str(out)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
    assert r.stdout.count("k_ne = ") == 2 and "alpha = " in r.stdout
