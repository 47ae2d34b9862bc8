"""cfbs from Python: checked stability for command-filtered backstepping.

Each function is one of the command line's jobs, on the same library:

- :func:`run` simulates a scenario and runs every check: the verdict, each check with its
  figures, the switches, and the trace as numpy arrays by column (a pandas DataFrame with
  :meth:`RunResult.frame` when pandas is installed);
- :func:`certify` and :func:`check` make and re-check stability certificates, their exact
  numbers as :class:`fractions.Fraction` with floats beside them; a certificate is the
  same JSON file the command line writes and reads;
- :func:`regress`, :func:`campaign` and :func:`sos` compare gain sets, run randomized
  campaigns and search SOS Lyapunov functions.

A bad input raises :class:`InputError`, naming the file, the field and the reason. A
check that fails is a result (``result.verdict == "failed"``), not an exception. The GIL
is released while cfbs simulates, so other Python threads run meanwhile.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _cfbs

__all__ = [
    "InputError",
    "Check",
    "Switch",
    "RunResult",
    "Claim",
    "Certificate",
    "ClaimCheck",
    "CheckResult",
    "run",
    "certify",
    "load_certificate",
    "check",
    "regress",
    "campaign",
    "sos",
    "exact",
    "VEHICLES",
    "FAULTS",
    "__version__",
]

__version__, _vehicles, _faults = _cfbs.about()
#: The vehicles (a scenario's ``example``) this build knows.
VEHICLES: List[str] = list(_vehicles)
#: The faults :func:`run` and :func:`campaign` can inject.
FAULTS: List[str] = list(_faults)

PathLike = Union[str, "os.PathLike[str]"]


class InputError(ValueError):
    """A bad input: the file, the field (a dotted path) and the reason."""

    def __init__(self, file: str, field: str, reason: str):
        super().__init__(f"{file}: {field}: {reason}")
        self.file = file
        self.field = field
        self.reason = reason


def _call(f: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    try:
        return f(*args, **kwargs)
    except _cfbs.InputError as e:
        raise InputError(*e.args) from None


# an exact rational as the certificates write it: an integer or a fraction of integers
_RATIONAL = re.compile(r"^-?[0-9]+(/[0-9]+)?$")


def _leaves(value: Any, leaf: Callable[[Any], Any]) -> Any:
    """``value`` with ``leaf`` applied to every value that is not a list or a dict."""
    if isinstance(value, list):
        return [_leaves(v, leaf) for v in value]
    if isinstance(value, dict):
        return {k: _leaves(v, leaf) for k, v in value.items()}
    return leaf(value)


def exact(value: Any) -> Any:
    """``value`` (a certificate's JSON) with every exact rational (``"8661/10000"``) as a
    :class:`~fractions.Fraction`, recursively; other values as they are."""
    return _leaves(value, lambda v: Fraction(v) if isinstance(v, str) and _RATIONAL.match(v) else v)


def _floats(value: Any) -> Any:
    """``value`` with every Fraction as a float."""
    return _leaves(value, lambda v: float(v) if isinstance(v, Fraction) else v)


def _scenario_args(scenario: Union[PathLike, Mapping[str, Any]], base: Optional[PathLike]) -> Dict[str, Any]:
    if isinstance(scenario, Mapping):
        return {"text": json.dumps(scenario), "name": "<dict>", "base": None if base is None else os.fspath(base)}
    if base is not None:
        raise TypeError("base applies to a scenario given as a dict")
    return {"path": os.fspath(scenario)}


# ---------------------------------------------------------------------------- runs


@dataclass(frozen=True)
class Check:
    """One check of a run: its name, behavior (or None), status (``"passed"``,
    ``"failed"``, ``"outside-assumptions"``), summary and figures (name to value)."""

    name: str
    behavior: Optional[str]
    status: str
    summary: str
    figures: Dict[str, Any]
    covered_by: Optional[str] = None

    @property
    def failed(self) -> bool:
        return self.status == "failed"


@dataclass(frozen=True)
class Switch:
    """A transition between behaviors at time ``t`` (s), with V of the new behavior at its start."""

    t: float
    from_behavior: str
    to_behavior: str
    v_at_start: float


@dataclass
class RunResult:
    """What :func:`run` gives."""

    #: ``"passed"``, ``"failed"`` or ``"not verified"``.
    verdict: str
    #: Every check.
    checks: List[Check]
    #: The transitions between behaviors.
    switches: List[Switch]
    #: The trace's numeric columns by name (``t``, ``segment``, the states, the outputs,
    #: ``V_<behavior>``), in SI units (docs/TRACE.md), one value per row.
    trace: Dict[str, np.ndarray]
    #: The active behavior at each row.
    behavior: np.ndarray
    #: ``report.json``'s whole document.
    report: Dict[str, Any]
    #: The folder written, if one was asked for.
    out: Optional[str] = None
    _columns: List[str] = field(default_factory=list, repr=False)

    @property
    def passed(self) -> bool:
        """Whether the verdict is passed (a run that is not verified is not passed)."""
        return self.verdict == "passed"

    @property
    def exit_code(self) -> int:
        """The command line's exit code for this verdict (0 passed, 1 failed, 3 not verified)."""
        return {"passed": 0, "failed": 1, "not verified": 3}[self.verdict]

    def failed_checks(self) -> List[Check]:
        return [c for c in self.checks if c.failed]

    def check_named(self, name: str, behavior: Optional[str] = None) -> List[Check]:
        return [c for c in self.checks if c.name == name and (behavior is None or c.behavior == behavior)]

    def frame(self):
        """The trace as a pandas DataFrame (columns as in ``trace.csv``); needs pandas."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("RunResult.frame needs pandas (pip install pandas)") from e
        data: Dict[str, Any] = {"t": self.trace["t"], "behavior": self.behavior}
        for name in self._columns[1:]:
            data[name] = self.trace[name]
        return pd.DataFrame(data, copy=False)


# a check's own fields in report.json; the rest are its figures
_CHECK_FIELDS = {"name", "behavior", "passed", "status", "summary", "covered_by"}


def _verdict(v: str) -> str:
    return {"passed": "passed", "failed": "failed", "not-verified": "not verified"}.get(v, v)


def run(
    scenario: Union[PathLike, Mapping[str, Any]],
    faults: Sequence[str] = (),
    trace_period: Optional[float] = None,
    *,
    base: Optional[PathLike] = None,
    out: Optional[PathLike] = None,
) -> RunResult:
    """Simulates ``scenario`` and runs every check.

    ``scenario`` is a scenario file's path, or a dict with a scenario file's structure (its
    ``vehicle`` and ``gains`` files read from the folder ``base``, else from the files built
    into cfbs: ``vehicles/cetus2.toml``, ``gains/paper.toml``, ...). ``faults`` are injected
    on purpose (:data:`FAULTS`). The trace holds a row every ``trace_period`` seconds
    (default 0.01) and the first and last row of every activation. With ``out`` the run's
    folder (trace.csv, report.json, report.md, report.html, figures) is written there too.
    """
    args = _scenario_args(scenario, base)
    text, names, arrays, behavior = _call(
        _cfbs.run,
        faults=list(faults),
        trace_period=trace_period,
        out=None if out is None else os.fspath(out),
        **args,
    )
    report = json.loads(text)
    checks = [
        Check(
            name=c["name"],
            behavior=c.get("behavior"),
            status=c["status"],
            summary=c.get("summary", ""),
            figures={k: v for k, v in c.items() if k not in _CHECK_FIELDS},
            covered_by=c.get("covered_by"),
        )
        for c in report["checks"]
    ]
    switches = [Switch(w["t"], w["from"], w["to"], w["v_at_start"]) for w in report.get("switches", [])]
    return RunResult(
        verdict=_verdict(report["verdict"]),
        checks=checks,
        switches=switches,
        trace=dict(zip(names, arrays)),
        behavior=np.array(behavior, dtype=object),
        report=report,
        out=None if out is None else os.fspath(out),
        _columns=list(names),
    )


# -------------------------------------------------------------------- certificates


@dataclass(frozen=True)
class Claim:
    """One claim of a certificate: its id (``"auv/B1/rate"``), kind, statement, verdict
    (``"proved"``, ``"refuted"``, ``"undecided"``) and detail; ``derived`` and ``evidence``
    with every exact number as a Fraction, and the same as floats beside them."""

    id: str
    kind: str
    statement: str
    verdict: str
    detail: str
    derived: Dict[str, Any]
    evidence: Dict[str, Any]

    @property
    def derived_float(self) -> Dict[str, Any]:
        return _floats(self.derived)

    @property
    def evidence_float(self) -> Dict[str, Any]:
        return _floats(self.evidence)


class Certificate:
    """A stability certificate: the JSON ``cfbs certify`` writes and ``cfbs check`` reads,
    kept as its text (so that it is written back byte for byte)."""

    def __init__(self, text: str, name: str = "<certificate>"):
        self.text = text
        self.name = name
        self.document: Dict[str, Any] = json.loads(text)
        self.claims: List[Claim] = [
            Claim(
                id=c["id"],
                kind=c["kind"],
                statement=c.get("statement", ""),
                verdict=c["verdict"],
                detail=c.get("detail", ""),
                derived=exact(c.get("derived") or {}),
                evidence=exact(c.get("evidence") or {}),
            )
            for c in self.document.get("claims", [])
        ]

    @property
    def gains_sha256(self) -> str:
        return self.document["gains_sha256"]

    @property
    def all_proved(self) -> bool:
        return bool(self.claims) and all(c.verdict == "proved" for c in self.claims)

    def claim(self, id: str) -> Claim:
        for c in self.claims:
            if c.id == id:
                return c
        raise KeyError(id)

    def write(self, path: PathLike) -> None:
        """Writes the certificate's JSON to ``path`` (the bytes ``cfbs certify -o`` writes)."""
        tmp = os.fspath(path) + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(self.text)
        os.replace(tmp, path)

    def __repr__(self) -> str:
        proved = sum(c.verdict == "proved" for c in self.claims)
        return f"Certificate({self.name!r}: {proved} of {len(self.claims)} claims proved)"


def _gains_args(gains: Union[PathLike, Mapping[str, Any], None], prefix: str = "") -> Dict[str, Any]:
    if gains is None:
        return {}
    if isinstance(gains, Mapping):
        return {prefix + "text": json.dumps(gains)}
    return {prefix + "path": os.fspath(gains)}


def _vehicle_args(vehicle: Optional[PathLike]) -> Dict[str, Any]:
    return {} if vehicle is None else {"vehicle": os.fspath(vehicle)}


def certify(gains: Union[PathLike, Mapping[str, Any]], vehicle: Optional[PathLike] = None) -> Certificate:
    """Certifies a gains file (its path) or a dict with a gains file's structure; with
    ``vehicle``, the vehicle file its saturation margins are about (``cfbs certify
    --vehicle``), so that they are certified too."""
    name = "<dict>" if isinstance(gains, Mapping) else os.fspath(gains)
    return Certificate(_call(_cfbs.certify, **_gains_args(gains), **_vehicle_args(vehicle)), name)


def load_certificate(path: PathLike) -> Certificate:
    """Reads a certificate file (``cfbs certify``'s or :meth:`Certificate.write`'s)."""
    with open(path, encoding="utf-8") as f:
        return Certificate(f.read(), os.fspath(path))


@dataclass(frozen=True)
class ClaimCheck:
    """One claim re-checked: its verdict and detail, and its rate and ISS gain where it has
    them, exact (Fraction) and as floats."""

    id: str
    verdict: str
    detail: str
    rate: Optional[Fraction]
    gamma: Optional[Fraction]
    rate_float: Optional[float]
    gamma_float: Optional[float]


@dataclass(frozen=True)
class CheckResult:
    """What :func:`check` gives: ``passed`` when every claim re-verified exactly as proved
    and nothing was rejected."""

    passed: bool
    proved: int
    claims: List[ClaimCheck]
    problems: List[Dict[str, str]]
    document: Dict[str, Any]


def _number(x: Optional[Dict[str, Any]]):
    if not x:
        return None, None
    return Fraction(x["exact"]), float(x["float"])


def check(
    certificate: Union[Certificate, PathLike, Mapping[str, Any]],
    gains: Union[PathLike, Mapping[str, Any], None] = None,
    vehicle: Optional[PathLike] = None,
) -> CheckResult:
    """Re-checks a certificate (a :class:`Certificate`, a file's path or its JSON as a
    dict) exactly, against the gains file or dict ``gains`` when given (with ``vehicle``,
    the vehicle file its saturation margins were certified with)."""
    if isinstance(certificate, Certificate):
        text, name = certificate.text, certificate.name
    elif isinstance(certificate, Mapping):
        text, name = json.dumps(certificate), "<dict>"
    else:
        name = os.fspath(certificate)
        try:
            with open(name, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise InputError(name, "(file)", f"cannot read the certificate: {e}") from None
    if vehicle is not None and gains is None:
        raise InputError(os.fspath(vehicle), "(vehicle)", "a vehicle goes with the gains it was certified with")
    doc = json.loads(_call(_cfbs.check, text, name, **_gains_args(gains, "gains_"), **_vehicle_args(vehicle)))
    claims = []
    for c in doc["claims"]:
        (rate, rate_f), (gamma, gamma_f) = _number(c.get("rate")), _number(c.get("gamma"))
        claims.append(ClaimCheck(c["id"], c["verdict"], c["detail"], rate, gamma, rate_f, gamma_f))
    return CheckResult(doc["passed"], doc["proved"], claims, doc["problems"], doc)


# ------------------------------------------------------- regressions, campaigns, SOS


def regress(
    baseline: PathLike,
    candidate: PathLike,
    scenarios: PathLike = "scenarios",
    threshold: Optional[float] = None,
    vehicle: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """Compares two gains files claim by claim and over the scenarios in the folder
    ``scenarios`` (``cfbs regress``'s document: ``regressed``, ``claims``, ``rows``, ...);
    with ``vehicle``, their saturation margins on that vehicle file too."""
    return exact(
        json.loads(
            _call(
                _cfbs.regress,
                os.fspath(baseline),
                os.fspath(candidate),
                os.fspath(scenarios),
                threshold,
                None if vehicle is None else os.fspath(vehicle),
            )
        )
    )


def _notebook_bar() -> Optional[Callable[[int, int], None]]:
    """A tqdm bar fed by a campaign's progress, in a notebook with tqdm installed."""
    try:
        from IPython import get_ipython  # type: ignore

        if get_ipython() is None or "IPKernelApp" not in get_ipython().config:
            return None
        from tqdm.auto import tqdm  # type: ignore
    except Exception:
        return None
    bar = None

    def tick(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=total, unit="mission")
        bar.update(done - bar.n)
        if done == total:
            bar.close()

    return tick


def campaign(
    spec: PathLike,
    missions: Optional[int] = None,
    jobs: Optional[int] = None,
    *,
    first: Optional[int] = None,
    faults: Sequence[str] = (),
    shrink: bool = True,
    out: Optional[PathLike] = None,
    progress: Union[None, bool, Callable[[int, int], None]] = None,
) -> Dict[str, Any]:
    """Runs a campaign file's randomized missions (its first ``missions``, from ``first``)
    on ``jobs`` threads (default: one per core) and returns its summary
    (``summary.json``'s document). ``out`` writes the campaign's folder as ``cfbs
    campaign`` does. ``progress``: a callable told ``(done, total)`` after each mission,
    ``True`` for a bar on the terminal, ``False`` for none; by default a tqdm bar in a
    notebook (with tqdm installed), else a bar when standard error is a terminal."""
    if progress is None:
        progress = _notebook_bar() or (os.isatty(2) if hasattr(os, "isatty") else False)
    text = _call(
        _cfbs.campaign,
        os.fspath(spec),
        missions=missions,
        first=first,
        jobs=jobs,
        faults=list(faults),
        shrink=shrink,
        out=None if out is None else os.fspath(out),
        progress=progress,
    )
    return json.loads(text)


def sos(problem: Union[PathLike, Mapping[str, Any]]) -> Dict[str, Any]:
    """Searches an SOS Lyapunov function for a problem file or dict (``cfbs sos``'s
    document: ``proved``, ``v`` with exact coefficients, ``detail``, ``conclusion``)."""
    if isinstance(problem, Mapping):
        return json.loads(_call(_cfbs.sos, text=json.dumps(problem)))
    return json.loads(_call(_cfbs.sos, path=os.fspath(problem)))
