"""Whatever a scenario file holds, load_scenario gives a Scenario the simulator takes, or one MissionError.

The mission fuzz is tests/formats/test_mission_fuzz.py; this covers scenarios, scenarios against missions
they were not written for, and inputs that once escaped; both share tests/formats/fuzzing.py.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from btnav.drivers.sim import build_sim_drivers
from btnav.errors import MissionError
from btnav.formats.mission import Mission, load_mission
from btnav.formats.scenario import SimRobotConfig, load_scenario
from tests.formats.fuzzing import assert_refusal, hidden_breaks, mutate, tagged_scalars
from tests.helpers import MISSIONS, REPO, fuzz_examples

SCENARIOS = sorted((MISSIONS / "scenarios").glob("*.yaml"))
SCENARIO_TEXTS = [p.read_text() for p in SCENARIOS] + [
    "world:\n  grid: |\n" + "    ........\n" * 10 + "obstacles:\n  - {walk: [[3, 0], [3, 1]], step_s: 1, to_s: 9}\n"
    "faults:\n  - {sensor: range, kind: stuck, from_s: 1, to_s: 2}\n"
]
MISSION_PATHS = sorted(MISSIONS.glob("*.yaml"))
_LOADED: dict[str, Mission] = {}


def mission(name: str) -> Mission:
    if name not in _LOADED:
        _LOADED[name] = load_mission(MISSIONS / f"{name}.yaml")
    return _LOADED[name]


def check(path: Path, raw: bytes, target: Mission) -> None:
    """Load ``raw`` as a scenario for ``target``: success the simulator accepts, or a good MissionError."""
    path.write_bytes(raw)
    try:
        scenario = load_scenario(path, target)
    except MissionError as exc:
        assert_refusal(exc, path, raw)
        return
    build_sim_drivers(target, scenario, seed=0).close()  # what the loader accepts, the simulator must take


def scratch(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz") / "scenario.yaml"


scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.sampled_from(["compass", "range", "encoders", "error", "none", "stuck", "....", "#..#"]),
)
values = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12,
)
cells = st.lists(st.integers(-2, 22), min_size=2, max_size=2)
times = st.one_of(st.floats(-5, 200), st.integers(-1, 200), st.none())
obstacles = st.fixed_dictionaries(
    {},
    optional={
        "cell": cells,
        "walk": st.lists(cells, max_size=5),
        "from_s": times,
        "to_s": times,
        "step_s": times,
    },
)
faults = st.fixed_dictionaries(
    {},
    optional={
        "sensor": st.sampled_from(["compass", "range", "encoders", "sonar"]),
        "kind": st.sampled_from(["error", "none", "stuck", "broken"]),
        "from_s": times,
        "to_s": times,
    },
)
robot = st.dictionaries(
    st.sampled_from([*(f.name for f in dataclasses.fields(SimRobotConfig)), "turn_rate"]),
    st.one_of(st.floats(-2, 400), st.integers(-1, 400), st.just("fast")),
    max_size=4,
)
worlds = st.builds(
    lambda rows, cols, ch: {"grid": [ch * cols] * rows},
    st.integers(1, 22),
    st.integers(1, 32),
    st.sampled_from([".", "0", "#", "x"]),
)
scenario_docs = st.fixed_dictionaries(
    {},
    optional={
        "world": worlds,
        "robot": robot,
        "obstacles": st.lists(obstacles, max_size=3),
        "faults": st.lists(faults, max_size=2),
        "obstacle": values,
    },
)


@settings(max_examples=fuzz_examples(120))
@given(doc=values)
def test_arbitrary_yaml_is_a_scenario_or_a_mission_error(tmp_path_factory, doc):
    """Arbitrary YAML data as a scenario never escapes as anything but a one-line MissionError."""
    check(scratch(tmp_path_factory), yaml.safe_dump(doc).encode(), mission("mall"))


@settings(max_examples=fuzz_examples(200))
@given(doc=scenario_docs, target=st.sampled_from(["mall", "paper", "restaurant"]))
def test_structured_scenarios_load_or_explain(tmp_path_factory, doc, target):
    """Scenarios over the real fields, with cells on and off the map, load into a simulator or fail clearly."""
    check(scratch(tmp_path_factory), yaml.safe_dump(doc).encode(), mission(target))


@settings(max_examples=fuzz_examples(200))
@given(base=st.sampled_from(SCENARIO_TEXTS), data=st.data())
def test_mutated_scenarios(tmp_path_factory, base, data):
    """Shipped scenarios with characters deleted, replaced or inserted never crash the loader."""
    text = mutate(base, data)
    target = data.draw(st.sampled_from(["mall", "mall", "paper"]))
    check(scratch(tmp_path_factory), text.encode("utf-8", "surrogatepass"), mission(target))


@settings(max_examples=fuzz_examples(100))
@given(value=tagged_scalars, brk=st.none() | hidden_breaks, data=st.data())
def test_tagged_scalars_and_hidden_breaks_in_scenarios(tmp_path_factory, value, brk, data):
    """Tagged scalars in any scenario field, and hidden line breaks anywhere, are refused in one line."""
    field = data.draw(st.sampled_from(["compass_noise_deg", "range_dropout", "speed_cm_s"]))
    text = f"# a comment{brk or ''}robot: {{{field}: {value}}}\n"
    check(scratch(tmp_path_factory), text.encode("utf-8", "surrogatepass"), mission("paper"))


@settings(max_examples=fuzz_examples(60))
@given(raw=st.binary(max_size=200))
def test_random_bytes_as_a_scenario(tmp_path_factory, raw):
    """Random bytes are refused with a MissionError (or, rarely, are a valid scenario)."""
    check(scratch(tmp_path_factory), raw, mission("paper"))


@pytest.mark.parametrize("scenario", SCENARIOS, ids=lambda p: p.stem)
@pytest.mark.parametrize("target", MISSION_PATHS, ids=lambda p: p.stem)
def test_every_shipped_scenario_against_every_mission(tmp_path: Path, scenario: Path, target: Path):
    """A scenario written for one mission, given another: it loads and simulates, or names the bad line."""
    check(tmp_path / "scenario.yaml", scenario.read_bytes(), load_mission(target))


def test_mall_crowd_against_the_paper_names_the_first_bad_cell():
    """The mall's crowd in the paper's smaller world: the first obstacle off the 10 x 8 map is named."""
    with pytest.raises(MissionError) as info:
        load_scenario(MISSIONS / "scenarios" / "mall-crowd.yaml", mission("paper"))
    assert info.value.field is not None and info.value.field.startswith("obstacles[")
    assert "outside the 10 x 8 map" in info.value.message or "is a wall" in info.value.message


# --- inputs that once escaped; each must be one MissionError -------------------------------------


FOUND = {
    "empty-world-map-file": "world: {file: empty.txt}\n",
    "deep-nesting": "obstacles: " + "[" * 600 + "]" * 600 + "\n",
    "5000-digit-number": "robot: {compass_noise_deg: " + "9" * 5000 + "}\n",
}


@pytest.mark.parametrize("name", list(FOUND))
def test_found_inputs_are_mission_errors(tmp_path: Path, name: str):
    """Inputs that escaped as TypeError / RecursionError / ValueError: each must be one MissionError."""
    text = FOUND[name]
    (tmp_path / "empty.txt").write_text("")
    path = tmp_path / "scenario.yaml"
    path.write_text(text)
    with pytest.raises(MissionError) as info:
        load_scenario(path, mission("paper"))
    assert info.value.line is not None and not isinstance(info.value, (TypeError, RecursionError))


ALIAS_BOMB = "\n".join(
    ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    + [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]
)


@pytest.mark.parametrize("loader", ["mission", "scenario"])
def test_alias_bomb_is_refused_promptly(tmp_path: Path, loader: str):
    """A 540-byte billion-laughs file (9^10 leaves) is refused in bounded time, in a subprocess with a timeout."""
    path = tmp_path / "bomb.yaml"
    path.write_text(ALIAS_BOMB + "\n")
    load = (
        "load_mission(sys.argv[2])" if loader == "mission" else "load_scenario(sys.argv[2], load_mission(sys.argv[1]))"
    )
    code = (
        "import sys\nfrom btnav.errors import MissionError\nfrom btnav.formats.mission import load_mission\n"
        f"from btnav.formats.scenario import load_scenario\ntry:\n    {load}\nexcept MissionError as e:\n    print(e)\n"
    )
    try:
        done = subprocess.run(
            [sys.executable, "-c", code, str(MISSIONS / "paper.yaml"), str(path)],
            capture_output=True,
            text=True,
            timeout=20,
            cwd=REPO,
        )
    except subprocess.TimeoutExpired:
        pytest.fail("loading a 10-deep alias bomb took over 20 s")
    assert done.returncode == 0, done.stderr
    assert "aliases (*name) expand this to more than" in done.stdout
