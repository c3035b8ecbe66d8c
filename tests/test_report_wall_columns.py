"""Every wall time of the collisions, friction and free-flight tables says how it was taken: the minimum of N
runs with its spread (a run of at most ``collisions.LONG`` s), or one run (a run over LONG, too long to repeat
within the report's time); and every table of the collisions and friction sections states the duration its runs
simulated, as a column or in the text right above it.

Computed from the sections' own functions on small cases: the headers and prose of the markdown they return,
and, with the rule of ``collisions.timed_wall`` pushed to one end (everything cheap), that each header says what
its runs were. tests/test_report_wall_repeats.py holds the rule itself, and the other end (every run over LONG).
"""

import math
import re

import matplotlib.pyplot as plt
import pytest

from validation import builtin
from validation.report import collisions, free_flight, friction

QUIET = lambda *a, **k: None  # noqa: E731

# Small workloads (each section a few seconds); the report's own are run by the slow report test.
COLLISIONS = collisions.Workload(bounce_integrators=("exact", "rk4", "euler"), bounce_dts=(1e-2,), fine_dt=None,
                                 rest_integrators=("exact",), elastic_runs=(("exact", None),), elastic_duration=10.0,
                                 corner_duration=0.6, cradle_integrators=("exact",), two_box_integrators=("exact",),
                                 flat_integrators=("exact",), bullet_integrators=("exact",))
FRICTION = friction.Workload(tilts_deg=(10.0, 30.0), yaws_deg=(0.0, 45.0), roll_dts=(1e-2,),
                             stop_integrators=("exact",), bounce_integrators=("exact",),
                             stack_integrators=("exact",), stack_duration=1.0, stick_integrators=("exact",),
                             stick_duration=0.5, tipping_dts=(2e-3, 1e-3), tipping_duration=0.06)
G = 9.81  # m/s², the friction scenes' gravity (``friction.section``)
RACKET_DURATION = 0.5  # s of the tennis racket: every integrator, a fraction of a second each

# A header that names how its cells were timed (``collisions.wall_kind``).
KIND = re.compile(r"(\[s\], one run|, min of \d+(–\d+)? runs( or one run)?)$")


def racket_conservation():
    racket = builtin.resolve("tennis-racket").replace(duration=RACKET_DURATION)
    runs, seconds = free_flight._racket_runs(QUIET, racket)
    return free_flight.conservation(racket, runs, seconds)


def small_convergence(monkeypatch):
    monkeypatch.setattr(free_flight, "ORDER_DTS", (1e-2, 5e-3))
    monkeypatch.setattr(free_flight, "ADAPTIVE_RTOLS", (1e-5, 1e-7))
    monkeypatch.setattr(free_flight, "FIXED_STEP", ("euler", "rk4"))
    return free_flight.convergence(QUIET)


# name -> (monkeypatch) -> Section: every section the wall-time columns and prose of issue 24 (item 6) are in
SECTIONS = {
    "collisions.steps": lambda mp: collisions.steps(QUIET, COLLISIONS),
    "collisions.bounces": lambda mp: collisions.bounces(QUIET, COLLISIONS),
    "collisions.rest": lambda mp: collisions.rest(QUIET, COLLISIONS),
    "collisions.elastic": lambda mp: collisions.elastic(QUIET, COLLISIONS),
    "friction.rolling": lambda mp: friction.rolling(QUIET, FRICTION),
    "friction.stop": lambda mp: friction.stop(QUIET, FRICTION),
    "friction.backspin": lambda mp: friction.backspin(QUIET, FRICTION),
    "friction.at_rest": lambda mp: friction.at_rest(QUIET, FRICTION),
    "friction.tipping": lambda mp: friction.tipping(QUIET, FRICTION),
    "free_flight.conservation": lambda mp: racket_conservation(),
    "free_flight.convergence": small_convergence,
}
WITH_TABLE = [name for name in SECTIONS if name != "collisions.steps"]  # steps has its wall times in prose only
# name -> (monkeypatch) -> Section: every subsection of collisions and friction with a table (issue 24, item 1)
WITH_DURATION = {
    **{name: SECTIONS[name] for name in WITH_TABLE if not name.startswith("free_flight")},
    "collisions.corner": lambda mp: collisions.corner(QUIET, COLLISIONS),
    "collisions.cradles": lambda mp: collisions.cradles(QUIET, COLLISIONS),
    "collisions.two_boxes": lambda mp: collisions.two_boxes(QUIET, COLLISIONS),
    "collisions.flat": lambda mp: collisions.flat(QUIET, COLLISIONS),
    "collisions.bullet": lambda mp: collisions.bullet(QUIET, COLLISIONS),
    "collisions.events": lambda mp: collisions.events(QUIET, COLLISIONS),
    "friction.incline": lambda mp: friction.incline(QUIET, FRICTION, G),
    "friction.every_check": lambda mp: friction.every_check([friction.incline(QUIET, FRICTION, G),
                                                             friction.stop(QUIET, FRICTION)]),
}
# How the text right above a table states the one duration of all its runs ("every run for 1.07 s", "rk4 at
# dt = 0.01 s for 0.3 s", "for the first 0.16 s", "for the scene's 5 s").
DURATION_SAID = re.compile(r"\bfor (the (first|scene's) )?\d[\d.]*(e[+-]?\d+)? s\b")


def tables(markdown):
    """[(header cells, the text above)] of every markdown table: the text is every line since the previous
    table (or the start), the paragraphs that introduce it."""
    lines = markdown.splitlines()
    out, above = [], []
    for i, line in enumerate(lines):
        if line.startswith("|"):
            if i + 1 < len(lines) and lines[i + 1].startswith("|---"):
                out.append(([c.strip() for c in line.strip().strip("|").split(" | ")], "\n".join(above)))
            above = []
        else:
            above.append(line)
    return out


def wall_columns(markdown):
    """[(header, [cells])] of every column of every markdown table whose header names a wall time."""
    lines = markdown.splitlines()
    out = []
    for i, line in enumerate(lines[:-1]):
        if not (line.startswith("|") and lines[i + 1].startswith("|---")):
            continue
        header = [c.strip() for c in line.strip().strip("|").split(" | ")]
        body = []
        for row in lines[i + 2:]:
            if not row.startswith("|"):
                break
            body.append([c.strip() for c in row.strip().strip("|").split(" | ")])
        for k, h in enumerate(header):
            if "wall" in h:
                out.append((h, [r[k] for r in body]))
    return out


def run(name, monkeypatch):
    section = SECTIONS[name](monkeypatch)
    plt.close("all")
    return section


def prose(markdown):
    return "\n".join(line for line in markdown.splitlines() if not line.startswith("|"))


# --- how a column is named ------------------------------------------------------------------------------


def test_a_column_names_single_runs_repeated_runs_or_both():
    one, five, two = (collisions.Timing(1.0, 1.0, 1), collisions.Timing(0.01, 0.012, 5),
                      collisions.Timing(0.2, 0.21, 2))
    assert collisions.wall_header([one, one]) == "wall [s], one run"
    assert collisions.wall_header([five, five]) == "wall, min of 5 runs"
    assert collisions.wall_header([five, two]) == "wall, min of 2–5 runs"
    assert collisions.wall_header([one, five, two], "wall time") == "wall time, min of 2–5 runs or one run"
    assert collisions.wall_cell(one, [one]) == "1.00"  # the header says one run, and [s]
    assert collisions.wall_cell(one, [one, five]) == "1 s, 1 run"  # a mixed column: each cell says which
    assert collisions.wall_cell(five, [one, five]) == "min 10 ms, spread 10–12 ms over 5 runs"


# --- the sections, on small cases -----------------------------------------------------------------------


@pytest.mark.parametrize("name", WITH_TABLE)
def test_every_wall_column_says_whether_it_is_one_run_or_a_minimum(name, monkeypatch):
    section = run(name, monkeypatch)
    columns = wall_columns(section.markdown)
    assert columns, f"{name}: no wall column"
    for header, cells in columns:
        assert KIND.search(header), f"{name}: {header!r}"
        cells = [c for c in cells if c != "—"]  # the free-flight referee, exact, is not timed
        assert cells, f"{name}: {header!r} has no timed cell"
        if header.endswith("[s], one run"):
            assert all(re.fullmatch(r"\d+\.\d\d", c) for c in cells), (name, cells)
        else:  # a minimum: every cell its spread and number of runs, or "1 run" where the column has both
            assert all(re.search(r"over \d+ runs$|, 1 run$", c) for c in cells), (name, cells)
        assert "*wall" in prose(section.markdown), f"{name}: the text does not say how *wall* was timed"


@pytest.mark.parametrize("name", ["collisions.steps", "friction.tipping"])
def test_every_wall_time_in_prose_says_whether_it_is_one_run_or_a_minimum(name, monkeypatch):
    text = prose(run(name, monkeypatch).markdown)
    said = re.findall(r"of wall time, one run on this machine|wall time min \S+ m?s, spread \S+ m?s over \d+ runs",
                      text)
    assert len(said) == text.count("wall time") >= 1, re.findall(r".{60}wall time.{60}", text)


# --- the headers say what the runs were: everything cheap ------------------------------------------------


@pytest.mark.parametrize("name", WITH_TABLE + ["collisions.steps"])
def test_cheap_runs_are_the_minimum_of_several_with_their_spread(name, monkeypatch):
    monkeypatch.setattr(collisions, "CHEAP_RUN", math.inf)  # every run is cheap
    monkeypatch.setattr(collisions, "LONG", math.inf)  # and none is too long to repeat
    monkeypatch.setattr(collisions, "WALL_BUDGET", math.inf)
    monkeypatch.setattr(collisions, "WALL_REPEATS", 2)
    section = run(name, monkeypatch)
    for header, cells in wall_columns(section.markdown):
        assert header.endswith(", min of 2 runs"), (name, header)
        for cell in [c for c in cells if c != "—"]:
            low, high = (float(v) for v in re.search(r"spread ([\d.]+)–([\d.]+) m?s over 2 runs$", cell).groups())
            assert low <= high, (name, cell)
    text = prose(section.markdown)
    assert "one run" not in text and "1 run" not in text, name


def test_the_work_precision_axis_says_how_its_points_were_timed(monkeypatch):
    monkeypatch.setattr(collisions, "CHEAP_RUN", math.inf)
    monkeypatch.setattr(collisions, "LONG", math.inf)
    monkeypatch.setattr(collisions, "WALL_BUDGET", math.inf)
    monkeypatch.setattr(collisions, "WALL_REPEATS", 2)
    section = SECTIONS["free_flight.convergence"](monkeypatch)
    (figure,) = section.figures
    labels = [ax.get_xlabel() for ax in figure.fig.axes]
    plt.close("all")
    assert "wall time [s], min of 2 runs" in labels, labels
    for point in section.data["work_precision"].values():
        assert point["runs"] == [2] * len(point["seconds"])
        assert all(lo <= hi for lo, hi in zip(point["seconds"], point["seconds_max"]))


# --- every table states the duration its runs simulated ---------------------------------------------------


@pytest.mark.parametrize("name", WITH_DURATION)
def test_every_table_states_the_duration_of_its_runs(name, monkeypatch):
    section = WITH_DURATION[name](monkeypatch)
    plt.close("all")
    found = tables(section.markdown)
    assert found, f"{name}: no table"
    for header, above in found:
        assert any(h.startswith("duration") for h in header) or DURATION_SAID.search(above), (
            f"{name}: the table {header[:3]}… states no duration, in a column or above it: {above[-200:]!r}")
