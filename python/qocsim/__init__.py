"""qocsim: QoC tables, 5G NR dimensioning, slot plans and closed-loop multi-AGV runs, and their
frames and videos (compare, render: the drawing libraries load on their first call).

Every function takes the keyword arguments of its command's flags, named without "--" and
with "_" (``--q-ul`` is ``q_ul``). A value is a str as on the command line (``"10ms"``), or a
number in SI units: durations in seconds, frequencies in Hz, sizes in bits. Results carry
durations in seconds and numpy arrays. Bad input raises ValueError (TypeError for a wrong type
or an unknown argument, FileNotFoundError for a missing file) with the message the CLI prints.
help() of each function lists its keyword arguments with their units and defaults. See
docs/python.md.
"""
import json
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np

from . import _qocsim
from ._qocsim import Scene

__version__ = _qocsim.version
__all__ = ["table", "dimension", "tbs", "schedule", "load_scene", "run", "paper", "ablation",
           "sweep", "compare", "render",
           "Table", "Plan",
           "Run", "Scene"]


@dataclass(frozen=True)
class Table:
    """A QoC table (qocsim table): one row per (curve, delay, reliability) point.

    columns: a numpy array per column of table.csv, one entry per row (text as str, integers as
    int64); a column NAME_ms is NAME here, in seconds (d_e2e, d_alloc: NaN when the point has no
    allocation delay). The columns, from the declaration the CSV is written from:

    """
    columns: Dict[str, np.ndarray]
    auc_max: float
    backhaul: str
    parameters: Dict[str, Any]  # table.json's, with the seed
    csv: str  # table.csv, byte for byte what qocsim table writes

    def __getattr__(self, name):
        try:
            return self.columns[name]
        except KeyError:
            raise AttributeError(name) from None

    def __len__(self):
        return len(self.columns["p"])

    def of_curve(self, name: str) -> Dict[str, np.ndarray]:
        """The rows of one curve ("deterministic", "reliability", "stochastic", "grid", ...)."""
        keep = self.columns["curve"] == name
        return {k: v[keep] for k, v in self.columns.items()}

    def to_pandas(self):
        """The table as a pandas DataFrame, one column per table.csv column (pandas is optional:
        python3-pandas, or pip install qocsim[pandas])."""
        return _pandas().DataFrame(self.columns)


Table.__doc__ += _qocsim.output_columns("table.csv")


@dataclass(frozen=True)
class Plan:
    """A slot plan (qocsim schedule). robots: arrays per robot (d_e2e, d_alloc [s], e2e_slots,
    alloc_slots, p, q, ul_prbs, dl_prbs) and lists of slot indices (ul_slots, dl_slots);
    document: plan.json as a dict (status, solver, objective, the parameters, ...)."""
    robots: Dict[str, Any]
    document: Dict[str, Any]
    json: str  # plan.json as qocsim schedule writes it

    @property
    def objective(self) -> float:
        return self.document["objective"]


@dataclass(frozen=True)
class Run:
    """A closed-loop run (qocsim run). metrics: metrics.json as a dict; curves: t [s] and the
    mean, p50, p90, max of |delta_i| [m] over the robots; delta: (samples, robots) |delta_i(t)|
    [m] at curves["t"]; trajectory: (frames, robots, 3) x [m], y [m], yaw [rad] at
    trajectory_t [s] (None unless frame_interval > 0)."""
    metrics: Dict[str, Any]
    curves: Dict[str, np.ndarray]
    delta: np.ndarray
    curves_csv: str
    trajectory: Optional[np.ndarray] = None
    trajectory_t: Optional[np.ndarray] = None
    trajectory_csv: Optional[str] = None

    def to_pandas(self):
        """The disagreement curves as a pandas DataFrame: t [s], the mean, p50, p90 and max of
        |delta_i| [m] over the robots (pandas is optional, as for Table.to_pandas)."""
        return _pandas().DataFrame(self.curves)


def _pandas():
    try:
        import pandas
    except ImportError as e:
        raise ImportError("to_pandas() needs pandas (Debian: python3-pandas; pip install "
                          "qocsim[pandas])") from e
    return pandas


def table(scene: Optional[str] = None, overrides: Optional[Dict[str, Any]] = None,
          force: bool = False, **fields) -> Table:
    """The Monte-Carlo (or exact) QoC table of the fields, or of a scene with its overrides
    (qocsim table [--scene S --set k=v]). Releases the GIL; Ctrl-C raises KeyboardInterrupt."""
    r = _qocsim.table(scene=None if scene is None else str(scene),
                      overrides=_override_list(overrides), force=force, **fields)
    doc = json.loads(r["json"])
    return Table(r["columns"], r["auc_max"], r["backhaul"], {**doc["parameters"], "seed": doc["seed"]},
                 r["csv"])


def dimension(sinr: Optional[float] = None, target_bler: float = 0.1, **fields) -> Dict[str, Any]:
    """PRBs per robot, slots per period and the largest fleet: qocsim dimension --json."""
    return json.loads(_qocsim.dimension(sinr=sinr, target_bler=target_bler, **fields))


def tbs(**fields) -> Dict[str, Any]:
    """The transport block of one allocation: qocsim tbs --json."""
    return json.loads(_qocsim.tbs(**fields))


def schedule(scheme: int = 1, **fields) -> Plan:
    """One slot plan of one scheme (1 max QoC, 2 min delay, 3 max delay, 4 min delay with
    Q > 0): qocsim schedule. Releases the GIL."""
    r = _qocsim.schedule(scheme=scheme, **fields)
    return Plan(r["robots"], json.loads(r["json"]), r["json"])


def load_scene(path, overrides: Optional[Dict[str, Any]] = None) -> Scene:
    """A scene file with overrides {"key.path": value} (qocsim run --set key.path=value). Scene
    values carry their units as text, as in the file: {"network.period": "10ms"}."""
    return _qocsim.load_scene(str(path), _override_list(overrides))


def run(scene, seed: Optional[int] = None, model: Optional[str] = None, reference: bool = True,
        frame_interval: float = 0.0, force: bool = False) -> Run:
    """The closed loop of a scene (a Scene or a path): qocsim run [--seed] [--model]
    [--no-reference when reference=False]. frame_interval [s] > 0 records the trajectory.
    Releases the GIL; Ctrl-C raises KeyboardInterrupt."""
    seed = _seed(seed)  # before the scene is read, as the CLI checks its flags
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    r = _qocsim.run(scene, seed=seed, model=model,
                    reference=reference, frame_interval=float(frame_interval), force=force)
    return Run(json.loads(r["metrics"]), r["curves"], r["delta"], r["curves_csv"],
               r.get("trajectory"), r.get("trajectory_t"), r.get("trajectory_csv"))


for _function in (table, dimension, tbs, schedule):
    _function.__doc__ += _qocsim.arguments_doc(_function.__name__)


def _seed(seed) -> Optional[int]:
    """A seed argument checked as --seed is: None, or an int >= 0 (numpy's too)."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed: expected an int, got {type(seed).__name__}")
    if seed < 0:
        raise ValueError(f"seed: must be >= 0, got {seed}")
    return int(seed)


def _override_list(overrides) -> List[str]:
    if overrides is None:
        return []
    if not isinstance(overrides, dict):
        raise TypeError(f"overrides: expected a dict, got {type(overrides).__name__}")
    out = []
    for key, value in overrides.items():
        if isinstance(value, bool):
            value = "true" if value else "false"
        out.append(f"{key}={value}")
    return out


def paper(**fields) -> Dict[str, Any]:
    """The paper's whole evaluation (qocsim paper): {"cases": [...], "claims": [...], ...} as
    results.json, "csv" (results.csv) and "report" (report.md). Takes qocsim paper's flags
    (runs, robots, table_runs, ...). Releases the GIL; Ctrl-C raises KeyboardInterrupt."""
    r = _qocsim.paper(**fields)
    doc = json.loads(r["json"])
    doc["csv"], doc["report"] = r["csv"], r["report"]
    return doc


paper.__doc__ += _qocsim.arguments_doc("paper")


def ablation(scene, seeds: int = 3, force: bool = False) -> Dict[str, Any]:
    """The physical-effects ablation of a scene (qocsim ablation --seeds): ablation.json as a
    dict, with "csv" and "markdown" (ablation.csv, ablation.md)."""
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    r = _qocsim.ablation(scene, seeds=seeds, force=force)
    doc = json.loads(r["json"])
    doc["csv"], doc["markdown"] = r["csv"], r["markdown"]
    return doc


def sweep(spec, threads: int = 0, yes: bool = False) -> Dict[str, Any]:
    """Every work item of a sweep spec (qocsim sweep SPEC; docs/sweeps.md), in memory: {"csv":
    sweep.csv, "json": sweep.json as a dict, "files": every output qocsim sweep writes in its
    results/, by name, as bytes}. The items are the CLI's, so sweep.csv is its bytes. A spec
    above its max_points or max_core_hours needs yes=True. Nothing is journalled (the CLI's
    sweep resumes; this does not). Releases the GIL; Ctrl-C raises KeyboardInterrupt."""
    files = _qocsim.sweep(str(spec), threads=threads, yes=yes)
    return {"csv": files["sweep.csv"].decode(), "json": json.loads(files["sweep.json"]),
            "files": files}


def _drawing():
    """qocsim._render: the GL, font, mesh and video libraries load here, on the first call that
    draws, not with `import qocsim`."""
    from . import _render
    return _render


def compare(scene, panels, out: str = "out/compare", seed: Optional[int] = None,
            force: bool = False, **video) -> Dict[str, Any]:
    """The same scene in 2 to 6 variants on the same seed (qocsim compare SCENE --panel ...):
    panels is a list of "LABEL: key=value; ..." (scene overrides; "network=perfect" for a
    perfect network) or a dict {LABEL: {key: value, ...}}. Writes out/ as the CLI does
    (panel_K/, compare.json, curves.svg, report.html) and, when video= or frames= is given, the
    panels side by side; returns compare.json as a dict. Releases the GIL."""
    if isinstance(panels, dict):
        panels = [f"{label}: " + "; ".join(_override_list(sets)) for label, sets in panels.items()]
    elif isinstance(panels, str) or not all(isinstance(p, str) for p in panels):
        raise TypeError("panels: expected a list of 'LABEL: key=value; ...' or a dict "
                        "{LABEL: {key: value}}")
    return json.loads(_drawing().compare(str(scene), list(panels), out=str(out), seed=_seed(seed),
                                         force=force, **video))


def render(run_dir, force: bool = False, **video) -> int:
    """A recorded run drawn again (qocsim render DIR): DIR is a qocsim run's output directory
    (its recording.json); video= writes an MP4, frames= a PNG per frame. Returns the number of
    frames. Releases the GIL."""
    return _drawing().render(str(run_dir), force=force, **video)


for _function in (compare, render):
    _function.__doc__ += _qocsim.arguments_doc(_function.__name__)
