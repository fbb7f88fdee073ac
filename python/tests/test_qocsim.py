"""qocsim's Python module against its CLI: the same numbers for the same parameters and seed,
the same messages for bad input, nothing written by a call that raised, the GIL released,
Ctrl-C honoured, no references leaked."""
import _thread
import csv
import ctypes
import io
import json
import os
import sys
import threading
import time

import numpy as np
import pytest

import qocsim

SMALL_TABLE = dict(robots=8, runs=40, seed=3, reliability_points=5,
                   curve=["deterministic", "reliability", "stochastic"])
SMALL_TABLE_FLAGS = ["--robots", "8", "--runs", "40", "--seed", "3", "--reliability-points", "5",
                     "--curve", "deterministic,reliability,stochastic"]


def read_csv(text):
    return list(csv.DictReader(io.StringIO(text)))


# ---- tbs and dimension ---------------------------------------------------------------------------

def test_tbs_is_the_cli_json_and_the_hand_computed_block(cli):
    # 10 PRBs, MCS 5 of table 1 (Qm 2, R 379/1024), 14 symbols, 12 DM-RS REs: N_RE = 1560,
    # N_info = 1560 * 379/1024 * 2 = 1154.77 -> TBS 1160 (TS 38.214 Table 5.1.3.2-1).
    r = qocsim.tbs(prbs=10, mcs=5)
    assert r == cli.json("tbs", "--prbs", 10, "--mcs", 5, "--json")
    assert r["tbs"] == 1160 and r["n_re"] == 1560
    assert qocsim.tbs(prbs=273, qm=8, rate=948) == cli.json(
        "tbs", "--prbs", 273, "--qm", 8, "--rate", 948, "--json")


def test_dimension_takes_si_numbers_or_the_cli_text(cli):
    flags = ["dimension", "--robots", 40, "--bandwidth", "100MHz", "--period", "5ms",
             "--payload", "640B", "--json"]
    expected = cli.json(*flags)
    assert qocsim.dimension(robots=40, bandwidth=100e6, period=0.005, payload=5120) == expected
    assert qocsim.dimension(robots=40, bandwidth="100MHz", period="5ms", payload="640B") == expected
    assert qocsim.dimension(sinr=12.5) == cli.json("dimension", "--sinr", 12.5, "--json")


# ---- table ---------------------------------------------------------------------------------------

def test_table_is_the_cli_table_byte_for_byte(cli, tmp_path):
    cli("table", *SMALL_TABLE_FLAGS, "--out", tmp_path / "t")
    t = qocsim.table(**SMALL_TABLE)
    assert t.csv == (tmp_path / "t" / "table.csv").read_text()
    rows = read_csv(t.csv)
    assert len(t) == len(rows) and len(rows) > 10
    for name, column in [("p", "p"), ("auc_mean", "auc_mean"), ("qoc", "qoc"),
                         ("auc_ci95", "auc_ci95"), ("unstable_fraction", "unstable_fraction")]:
        np.testing.assert_array_equal(t.columns[name], [float(r[column]) for r in rows])
    # Durations in seconds: the CSV's column d_e2e_ms times 1e-3, under the name d_e2e.
    np.testing.assert_array_equal(t.d_e2e, [float(r["d_e2e_ms"]) * 1e-3 for r in rows])
    np.testing.assert_array_equal(t.diverged_runs, [int(r["diverged_runs"]) for r in rows])
    assert set(t.columns) == {c.removesuffix("_ms") for c in rows[0]}
    assert list(t.curve) == [r["curve"] for r in rows]
    doc = json.loads((tmp_path / "t" / "table.json").read_text())
    assert t.auc_max == doc["auc_max"]


def test_table_paper_claims_auc_grows_with_delay_and_falls_with_reliability():
    t = qocsim.table(robots=8, runs=200, seed=1, reliability_points=6,
                     curve=["deterministic", "reliability"], method="exact")
    det, rel = t.of_curve("deterministic"), t.of_curve("reliability")
    assert np.all(np.diff(det["auc_mean"]) > 0), det["auc_mean"]
    assert np.all(np.diff(rel["auc_mean"][1:]) < 0), rel["auc_mean"]  # p = 0 never converges
    assert np.all(det["method"] == "exact")
    np.testing.assert_array_equal(det["auc_ci95"], 0.0)  # exact: no sampling, no interval


def test_table_of_a_scene_is_qocsim_table_scene(cli, tmp_path, assets):
    scene = assets / "scenes" / "paper_d1.yaml"
    cli("table", "--scene", scene, "--set", "scheduler.table_runs=20", "--out", tmp_path / "t")
    t = qocsim.table(scene=scene, overrides={"scheduler.table_runs": 20})
    assert t.csv == (tmp_path / "t" / "table.csv").read_text()


def test_table_durations_in_seconds_equal_the_cli_text(cli):
    a = qocsim.table(robots=4, runs=10, curve="deterministic", period=0.02, horizon=1.5)
    b = qocsim.table(robots=4, runs=10, curve="deterministic", period="20ms", horizon="1500ms")
    assert a.csv == b.csv
    assert a.d_e2e.max() == pytest.approx(0.02)


# ---- schedule ------------------------------------------------------------------------------------

def test_schedule_is_the_cli_plan(cli, tmp_path):
    flags = ["--robots", 20, "--table-runs", 30, "--scheme", 1]
    cli("schedule", *flags, "--out", tmp_path / "plan.json")
    expected = json.loads((tmp_path / "plan.json").read_text())
    plan = qocsim.schedule(robots=20, table_runs=30, scheme=1)
    for doc in (expected, plan.document):  # what differs: how it was asked, how long it took
        doc.pop("solve_ms", None)
        doc.get("parameters", {}).pop("command", None)
    assert plan.document == expected
    robots = plan.robots
    assert len(robots["q"]) == 20
    assert plan.objective == pytest.approx(robots["q"].sum(), rel=1e-12)  # scheme 1: sum of Q
    np.testing.assert_array_less(0, robots["ul_prbs"])
    assert all(min(dl) > max(ul) for ul, dl in zip(robots["ul_slots"], robots["dl_slots"]))


# ---- runs ----------------------------------------------------------------------------------------

def test_run_is_qocsim_run_of_the_same_seed(cli, tmp_path, assets):
    scene_path = assets / "scenes" / "paper_d1.yaml"
    cli("run", scene_path, "--seed", 4, "--no-reference", "--set", "scheduler.table_runs=30",
        "--out", tmp_path / "r")
    scene = qocsim.load_scene(scene_path, {"scheduler.table_runs": 30})
    assert scene.robots == 80 and scene.model == "ideal" and scene.horizon == 2.0
    r = qocsim.run(scene, seed=4, reference=False, frame_interval=1 / 30)
    assert r.curves_csv == (tmp_path / "r" / "curves.csv").read_text()
    assert r.trajectory_csv == (tmp_path / "r" / "trajectory.csv").read_text()
    metrics = json.loads((tmp_path / "r" / "metrics.json").read_text())
    for doc in (metrics, r.metrics):
        doc.pop("timing", None)
    assert r.metrics == metrics
    rows = read_csv(r.curves_csv)
    np.testing.assert_array_equal(r.curves["t"], [float(x["time_s"]) for x in rows])
    np.testing.assert_array_equal(r.curves["max"], [float(x["max_m"]) for x in rows])
    assert r.delta.shape == (len(rows), 80)
    np.testing.assert_array_equal(r.delta.max(axis=1), r.curves["max"])
    assert r.trajectory.shape == (61, 80, 3)  # 2 s at 30 frames/s, both ends
    # Rendezvous: every robot ends much closer to the meeting point than it started.
    assert np.all(r.delta[-1] < 0.1 * r.delta[0])


def test_run_arrays_are_not_copies():
    r = qocsim.run(qocsim.load_scene(os.path.join(os.environ["QOCSIM_ASSETS"],
                                                  "scenes/paper_d1.yaml"),
                                     {"scheduler.table_runs": 10, "simulation.horizon": "0.2s"}),
                   seed=1, reference=False)
    for name in list(r.curves):
        a = r.curves.pop(name)
        assert not a.flags.owndata and a.base is not None  # a view of the C++ vector
        base = a.base
        del a
        assert sys.getrefcount(base) == 2  # only `base` holds it now: freed with the array


def test_same_seed_same_numbers_whatever_the_threads():
    a = qocsim.table(**SMALL_TABLE, threads=1)
    b = qocsim.table(**SMALL_TABLE, threads=2)
    assert a.csv == b.csv


# ---- paper, ablation ----------------------------------------------------------------------------

def test_paper_is_qocsim_paper_with_its_claims(cli, tmp_path):
    cli("paper", "--runs", 2, "--table-runs", 20, "--robots", 10, "--out", tmp_path / "p")
    expected = json.loads((tmp_path / "p" / "results.json").read_text())
    r = qocsim.paper(runs=2, table_runs=20, robots=10)
    assert r["report"] == (tmp_path / "p" / "report.md").read_text()
    for doc in (expected, r):
        for case in doc["cases"]:
            case.pop("solve_ms")  # the solver's wall-clock time
    assert r["cases"] == expected["cases"] and r["claims"] == expected["claims"]
    assert len(r["cases"]) == 48  # 2 rules x d1, d2 x 3 patterns x 4 schemes
    assert {c["verdict"] for c in r["claims"]} <= {"holds", "does not hold", "inconclusive"}
    with pytest.raises(TypeError, match="unexpected keyword argument 'pattern'"):
        qocsim.paper(pattern="UDUUD")  # the evaluation sweeps it


def test_ablation_is_qocsim_ablation(cli, tmp_path, assets):
    scene = assets / "scenes" / "paper_d1.yaml"
    sets = {"simulation.horizon": "0.2s", "scheduler.table_runs": 20}
    cli("ablation", scene, "--seeds", 2, *[a for k, v in sets.items() for a in ("--set", f"{k}={v}")],
        "--out", tmp_path / "a")
    expected = json.loads((tmp_path / "a" / "ablation.json").read_text())
    r = qocsim.ablation(qocsim.load_scene(scene, sets), seeds=2)
    for doc in (expected, r):
        doc.pop("scene")  # as it was named
        for level in doc["levels"]:
            level.pop("real_time_factor")  # wall-clock
    assert {k: r[k] for k in expected} == expected
    assert [l["level"] for l in r["levels"]][0] == "ideal"
    with pytest.raises(ValueError, match="^seeds: must be >= 2, got 1$"):
        qocsim.ablation(qocsim.load_scene(scene, sets), seeds=1)


# ---- bad input -----------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, flags, argument", [
    (dict(runs=1), ["table", "--runs", "1"], "runs"),
    (dict(period="10"), ["table", "--period", "10"], "period"),
    (dict(q_ul=1.5), ["table", "--q-ul", "1.5"], "q_ul"),
    (dict(curve="straight"), ["table", "--curve", "straight"], "curve"),
    (dict(robots=2.5), ["table", "--robots", "2.5"], "robots"),
])
def test_table_errors_raise_the_cli_message(cli, tmp_path, kwargs, flags, argument):
    os.chdir(tmp_path)
    message = cli.error(*flags).split(": ", 1)[1]
    with pytest.raises(ValueError) as e:
        qocsim.table(**kwargs)
    assert str(e.value) == f"{argument}: {message}"
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_docstrings_list_every_argument_with_its_unit_range_and_default():
    doc = qocsim.table.__doc__
    assert "    q_ul (float; in [0, 1]): uplink success probability\n        default: 0.99\n" in doc
    assert "    period (str or float [s]): control period tau, whole slots\n" in doc
    assert "    on_loss (str; one of hold, zero, timeout):" in doc
    assert "    curve (list of str; one of deterministic, reliability, stochastic, grid, measured)" in doc
    # Every argument the docstring lists is one the function takes (an unknown one is a
    # TypeError before any work; a known one with a wrong value a ValueError).
    arguments = doc.split("\nKeyword arguments")[1]
    names = [line.split(" (")[0].strip() for line in arguments.splitlines()
             if line.startswith("    ") and not line.startswith("        ") and " (" in line]
    assert len(names) == arguments.count("        default:") > 40
    for name in names:
        with pytest.raises((ValueError, OSError)):
            qocsim.table(**{name: "-nonsense-"})
    assert "    prbs (int" in qocsim.tbs.__doc__


def test_type_stubs_take_the_arguments_help_lists():
    import ast
    import pathlib
    stubs = ast.parse(pathlib.Path(qocsim.__file__).with_name("__init__.pyi").read_text())
    functions = {f.name: f for f in stubs.body if isinstance(f, ast.FunctionDef)}
    assert set(qocsim.__all__) - {"Table", "Plan", "Run", "Scene"} <= set(functions)
    for name in ("table", "dimension", "tbs", "schedule", "paper", "compare", "render"):
        arguments = getattr(qocsim, name).__doc__.split("\nKeyword arguments")[1]
        listed = [line.split(" (")[0].strip() for line in arguments.splitlines()
                  if line.startswith("    ") and not line.startswith("        ")]
        assert [a.arg for a in functions[name].args.kwonlyargs] == listed, name
    assert ast.unparse(functions["table"].returns) == "Table"


def test_to_pandas_gives_the_columns_as_a_data_frame(monkeypatch):
    pd = pytest.importorskip("pandas")
    t = qocsim.table(curve="deterministic", runs=20, robots=8)
    frame = t.to_pandas()
    assert list(frame.columns) == list(t.columns)
    assert len(frame) == len(t)
    assert (frame["auc_mean"].to_numpy() == t.auc_mean).all()
    assert (frame["curve"] == "deterministic").all()
    # Without pandas, an ImportError that says where to get it.
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="python3-pandas"):
        t.to_pandas()


def test_unknown_arguments_and_wrong_types_raise_type_error():
    with pytest.raises(TypeError, match="unexpected keyword argument 'robot'"):
        qocsim.table(robot=8)
    with pytest.raises(TypeError, match="^runs: expected a str, a path, a number or a bool, got list"):
        qocsim.table(runs=[1, 2])
    with pytest.raises(TypeError, match="seed"):
        qocsim.run("x.yaml", seed="1")


def test_other_functions_raise_the_cli_messages(cli, assets, tmp_path):
    msg = cli.error("tbs", "--prbs", 10, "--qm", 3, "--rate", 500).split(": ", 1)[1]
    with pytest.raises(ValueError, match=f"^qm: {msg}$"):
        qocsim.tbs(prbs=10, qm=3, rate=500)
    msg = cli.error("dimension", "--robots", 0).split(": ", 1)[1]
    with pytest.raises(ValueError, match=rf"^robots: {msg.replace('[', '.').replace(']', '.')}$"):
        qocsim.dimension(robots=0)
    with pytest.raises(ValueError, match="scheme"):
        qocsim.schedule(scheme=7)
    with pytest.raises(FileNotFoundError, match="no-such.yaml: cannot open scene file") as e:
        qocsim.load_scene(tmp_path / "no-such.yaml")
    assert e.value.filename == str(tmp_path / "no-such.yaml")
    with pytest.raises(ValueError, match="robots.count"):
        qocsim.load_scene(assets / "scenes" / "paper_d1.yaml", {"robots.count": -3})
    with pytest.raises(ValueError, match="^runs: is not used with scene"):
        qocsim.table(scene=assets / "scenes" / "paper_d1.yaml", runs=10)


def test_sweep_is_qocsim_sweep_byte_for_byte(cli, tmp_path, assets):
    spec = tmp_path / "spec.yaml"
    spec.write_text(f"""base: {assets / "scenes" / "paper_d1.yaml"}
set:
  simulation.horizon: 0.5s
compute: run
axes:
  - key: controller.kappa
    values: [0.5, 1.0]
seeds: {{from: 1, count: 2}}
metrics: [fleet_auc, qoc_mean]
outputs: [metrics, curves]
""")
    cli("sweep", spec, "--out", tmp_path / "cli", "--quiet")
    results = tmp_path / "cli" / "results"
    r = qocsim.sweep(spec, threads=1)
    assert r["csv"] == (results / "sweep.csv").read_text()
    written = {str(p.relative_to(results)) for p in results.rglob("*") if p.is_file()}
    assert set(r["files"]) == written - {"provenance.json", "sweep.svg", ".qocsim-output"}
    for name, content in r["files"].items():
        assert content == (results / name).read_bytes(), name
    assert r["json"]["points"] == 2
    assert qocsim.sweep(spec, threads=2)["files"] == r["files"]  # whatever the threads
    with pytest.raises(FileNotFoundError):
        qocsim.sweep(tmp_path / "none.yaml")


# ---- the GIL, Ctrl-C, references -----------------------------------------------------------------

def test_a_long_table_releases_the_gil():
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    thread = threading.Thread(target=count)
    thread.start()
    start = len(ticks)
    qocsim.table(robots=40, runs=300, seed=2, curve="stochastic", method="montecarlo", threads=1)
    during = len(ticks) - start
    stop.set()
    thread.join()
    assert during > 20  # the other thread ran while the table computed


def test_ctrl_c_interrupts_a_table():
    work = dict(robots=40, seed=2, curve="stochastic", method="montecarlo", threads=1)
    t0 = time.monotonic()
    qocsim.table(runs=100, **work)
    per_run = (time.monotonic() - t0) / 100
    runs = int(60 / per_run)  # a table of about a minute
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        qocsim.table(runs=runs, **work)
    assert time.monotonic() - t0 < 20  # stopped, not run to the end
    timer.join()


def test_ctrl_c_interrupts_a_closed_loop(assets):
    # 8 hinged-wheel AGVs for 400 s: a closed loop of about a minute, checked every period. The
    # same scene with ideal robots times its table and plan, so that Ctrl-C comes in the loop.
    keys = {"robots.count": 8, "controller.kappa": 12.5, "scheduler.table_runs": 20,
            "simulation.horizon": "400s"}
    scene = assets / "scenes" / "paper_d1.yaml"
    t0 = time.monotonic()
    qocsim.run(qocsim.load_scene(scene, {**keys, "robots.model": "ideal"}), seed=1,
               reference=False)
    setup = time.monotonic() - t0
    wheeled = qocsim.load_scene(scene, {**keys, "robots.model": "wheeled"})
    timer = threading.Timer(setup + 1.0, _thread.interrupt_main)
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        qocsim.run(wheeled, seed=1, reference=False)
    assert time.monotonic() - t0 < setup + 20  # stopped inside the loop, not at its end
    timer.join()


class MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in (
        "arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks",
        "fordblks", "keepcost")]


def allocated_bytes():
    """Bytes malloc has handed out and not had back (glibc's mallinfo2): C++ memory too."""
    mallinfo2 = ctypes.CDLL(None).mallinfo2
    mallinfo2.restype = MallInfo2
    info = mallinfo2()
    return info.uordblks + info.hblkhd


def test_no_references_leak_over_1000_calls():
    name = "".join(["prb", "s"])  # a fresh string: its count is ours alone
    fields = {name: 10}
    scene = dict(robots=2, runs=2, reliability_points=2, curve="reliability", method="exact")
    for _ in range(10):  # warm-up: imports, caches
        qocsim.tbs(mcs=5, **fields), qocsim.table(**scene)
    before, allocated = sys.getrefcount(name), allocated_bytes()
    for _ in range(1000):
        qocsim.tbs(mcs=5, **fields)
        t = qocsim.table(**scene)
    assert sys.getrefcount(name) == before
    # A table's 17 C++ vectors of 2 doubles are over 600 B: 0.6 MB over 1000 calls if leaked.
    assert allocated_bytes() - allocated < 100e3
    columns = t.columns
    for key in list(columns):
        a = columns.pop(key)
        if a.base is not None:
            base = a.base
            del a
            assert sys.getrefcount(base) == 2, key  # freed with its array


def test_compare_is_qocsim_compare_byte_for_byte(cli, tmp_path, assets):
    scene = assets / "scenes" / "paper_d1.yaml"
    cli("compare", scene, "--panel", "sent: robots.model=ideal", "--panel",
        "perfect: network=perfect", "--seed", 3, "--out", tmp_path / "cli", "--quiet")
    doc = qocsim.compare(scene, {"sent": {"robots.model": "ideal"}, "perfect": {"network": "perfect"}},
                         out=tmp_path / "py", seed=3)
    for name in ("compare.json", "curves.svg", "panel_1/trajectory.csv", "panel_2/trajectory.csv",
                 "panel_2/scene.resolved.yaml"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert doc == json.loads((tmp_path / "cli" / "compare.json").read_text())
    # The scene's link loses loops and the perfect network none, so it agrees sooner.
    sent, perfect = doc["panels"]
    assert perfect["loops_lost"] == 0 < sent["loops_lost"]
    assert perfect["fleet_auc_s"] < sent["fleet_auc_s"]
    assert doc["seed"] == 3
    with pytest.raises(ValueError, match="^panels: give 2 to 6 panels, got 1$"):
        qocsim.compare(scene, ["one: robots.model=ideal"], out=tmp_path / "one")
    with pytest.raises(TypeError, match="panels"):
        qocsim.compare(scene, "one: robots.model=ideal", out=tmp_path / "one")
    assert not (tmp_path / "one").exists()


def test_render_draws_a_recorded_run_and_loads_the_gl_libraries_only_then(cli, tmp_path, assets):
    run = tmp_path / "run"
    cli("run", assets / "scenes" / "paper_d1.yaml", "--fps", 5, "--no-reference", "--quiet",
        "--out", run)
    # In a fresh interpreter: import qocsim maps no GL, mesh or video library; render does.
    script = f"""
import qocsim
def mapped():
    return {{l.split()[-1].rsplit('/', 1)[-1].split('.so')[0] for l in open('/proc/self/maps')
            if '.so' in l}}
before = mapped()
n = qocsim.render({str(run)!r}, frames={str(tmp_path / "frames")!r}, size="64x48")
print(n, sorted({{'libEGL', 'libassimp', 'libfreetype'}} & before),
      sorted({{'libEGL', 'libassimp', 'libfreetype'}} & mapped()))
"""
    import subprocess
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    frames, before, after = out.stdout.split(" ", 2)
    # 2 s at 5 frames per second, both ends: 11 frames, each a 64 x 48 PNG.
    assert int(frames) == 11
    assert before == "[]" and after.strip() == "['libEGL', 'libassimp', 'libfreetype']"
    pngs = sorted((tmp_path / "frames").glob("*.png"))
    assert len(pngs) == 11
    header = pngs[0].read_bytes()[:24]
    assert header[:8] == b"\x89PNG\r\n\x1a\n"
    assert (int.from_bytes(header[16:20], "big"), int.from_bytes(header[20:24], "big")) == (64, 48)
    with pytest.raises(ValueError, match="^video: nothing to write"):
        qocsim.render(run)
    with pytest.raises(ValueError, match="^fps: must be in \\[1, 240\\], got 0$"):
        qocsim.render(run, frames=tmp_path / "f2", fps=0)
    with pytest.raises(FileNotFoundError, match="recording.json"):
        qocsim.render(tmp_path / "nowhere", frames=tmp_path / "f3")
    with pytest.raises(TypeError, match="camra"):
        qocsim.render(run, camra="top")
    assert not (tmp_path / "f2").exists() and not (tmp_path / "f3").exists()
