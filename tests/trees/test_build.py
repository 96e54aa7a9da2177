"""Trees from tree files: py_trees' parser builds them, every mistake is one line with file, line, node and
port, names come back, and a user can drop a recovery, add a wait or lengthen one."""

from __future__ import annotations

from pathlib import Path

import py_trees
import pytest

from btnav import blackboard as bb
from btnav.behaviours import ObstacleWait, TryBack
from btnav.errors import MissionError
from btnav.formats.mission import load_mission
from btnav.trees.build import build_tree
from btnav.trees.export import tree_xml
from btnav.trees.mission import create_mission_tree, mission_document, mission_visits
from btnav.trees.nodes import node_types

MISSION = """\
name: corridor
map:
  grid: |
    ......
    ......
keypoints:
  home: [1, 0]
  a: [0, 5]
  b: [1, 3]
start: home
bearings: {forward: 0, right: 90, backward: 180, left: 270}
behaviour: {obstacle_wait_s: 4}
"""


def shape(root: py_trees.behaviour.Behaviour) -> list[tuple[str, str, object, dict[str, object]]]:
    """Each node's class, name, memory and port values, in iterate() order: what "the same tree" means."""
    return [
        (type(n).__name__, n.name, getattr(n, "memory", None), dict(getattr(n, "port_values", {})))
        for n in root.iterate()
    ]


@pytest.fixture
def default_xml(tmp_path: Path) -> str:
    """The export of the corridor mission's default tree (the mission is written to tmp_path)."""
    (tmp_path / "corridor.yaml").write_text(MISSION)
    mission = load_mission(tmp_path / "corridor.yaml")
    bb.reset(mission)
    return tree_xml(create_mission_tree(mission))


def with_tree(tmp_path: Path, xml: str) -> py_trees.behaviour.Behaviour:
    """The tree of the corridor mission given ``xml`` as its tree file."""
    (tmp_path / "tree.xml").write_text(xml)
    (tmp_path / "own.yaml").write_text(MISSION + "tree: tree.xml\n")
    mission = load_mission(tmp_path / "own.yaml")
    bb.reset(mission)
    return create_mission_tree(mission)


def error_of(tmp_path: Path, xml: str) -> str:
    with pytest.raises(MissionError) as info:
        with_tree(tmp_path, xml)
    return str(info.value).replace(str(tmp_path) + "/", "")


def test_the_export_builds_the_same_tree(tmp_path, default_xml):
    """A mission whose tree: is the export of its default tree gets the same nodes, names and ports."""
    mission = load_mission(tmp_path / "corridor.yaml")
    bb.reset(mission)
    expected = shape(create_mission_tree(mission))
    assert shape(with_tree(tmp_path, default_xml)) == expected


def test_the_parser_builds_btnav_nodes_and_py_trees_composites(tmp_path, default_xml):
    """Behaviours are btnav's port-typed nodes; Sequence and Fallback are py_trees' own; visits know their key point."""
    root = with_tree(tmp_path, default_xml)
    kinds = {type(n).__name__ for n in root.iterate()}
    assert {"Sequence", "Selector", "ReactiveSequence", "ReactiveFallback", "KeepRunningUntilFailure"} <= kinds
    visits = mission_visits(root)
    assert [visits.target(v) for v in visits.children] == visits.order and visits.order[-1] == "home"
    assert [v.name for v in visits.children] == [f"Visit {kp}" for kp in visits.order]


def test_a_dropped_recovery_and_a_longer_wait(tmp_path, default_xml):
    """Without writing Python: TryBack removed, the wait lengthened to 8 s; the rest of the tree unchanged."""
    xml = default_xml.replace('<ObstacleWait wait_s="4"/>', '<ObstacleWait wait_s="8"/>')
    xml = "\n".join(line for line in xml.splitlines() if "<TryBack " not in line)
    root = with_tree(tmp_path, xml)
    assert not any(isinstance(n, TryBack) for n in root.iterate())
    waits = [n for n in root.iterate() if isinstance(n, ObstacleWait)]
    assert waits and all(w.port("wait_s") == 8.0 for w in waits)
    find = next(n for n in root.iterate() if n.name == "Find a way")
    assert [c.name for c in find.children] == ["Try right", "Try left"]


def test_a_second_wait_with_its_own_name_and_value(tmp_path, default_xml):
    """Another ObstacleWait after the first, named and valued in the file."""
    xml = default_xml.replace(
        '<ObstacleWait wait_s="4"/>', '<ObstacleWait wait_s="4"/>\n<ObstacleWait name="Wait once more" wait_s="2.5"/>'
    )
    root = with_tree(tmp_path, xml)
    drive_or_avoid = next(n for n in root.iterate() if n.name == "Drive or avoid")
    names = [c.name for c in drive_or_avoid.children]
    assert names == ["Drive", "Wait for obstacle", "Wait once more", "Recover", "Retry until timeout"]
    assert drive_or_avoid.children[2].port("wait_s") == 2.5


def test_a_port_left_out_takes_the_missions_value(tmp_path, default_xml):
    """An attribute removed from a node: that port is the mission's again."""
    root = with_tree(tmp_path, default_xml.replace('<ObstacleWait wait_s="4"/>', "<ObstacleWait/>"))
    assert next(n for n in root.iterate() if isinstance(n, ObstacleWait)).port("wait_s") == 4.0


@pytest.mark.parametrize(
    ("old", "new", "wanted"),
    [
        ('wait_s="4"', 'wait_s="-1"', "ObstacleWait port wait_s: -1 is out of range; it must be >= 0"),
        ('wait_s="4"', 'wait_s="soon"', "ObstacleWait port wait_s: expected a number, got 'soon'"),
        ('wait_s="4"', 'wait="4"', "ObstacleWait port wait: unknown port (did you mean 'wait_s'?)"),
        ('<DriveOneCell pwm="0.6"', '<DriveOneCell pwm="1.5"', "DriveOneCell port pwm: 1.5 is out of range"),
        ("<TryBack ", "<TryBackwards ", "TryBackwards: unknown node (did you mean 'TryBack'?)"),
        (' kp="a"/>', "/>", "SubTree Visit: no kp: a visit names the key point it visits"),
        (' kp="a"/>', ' kp="q"/>', "SubTree Visit: kp 'q' is not a key point of the mission"),
        ('<PlanPath kp="{kp}"/>', '<PlanPath kp="{key}"/>', "PlanPath port kp: {key} is not given to this subtree"),
        ('<PlanPath kp="{kp}"/>', "<PlanPath/>", "PlanPath port kp: missing: the key point"),
        ('<PlanPath kp="{kp}"/>', '<PlanPath kp="b"/><PlanPath kp="c"/>', "PlanPath port kp: 'c' is not a key point"),
        ('<PlanPath kp="{kp}"/>', '<PlanPath kp="{kp"/>', "write a value, or {name} for a port of the subtree"),
        ("<NoFault/>", "<NoFault><NoFault/></NoFault>", "NoFault: takes no children, has 1"),
        ('<Sequence name="Step">', '<Sequence name="Step" memory="false">', "Sequence port memory: unknown port"),
        ('ID="Visit" name="Visit a"', 'ID="Visits" name="Visit a"', "no <BehaviorTree ID='Visits'> in this file"),
        ('<PlanPath kp="{kp}"/>', '<SubTree ID="Visit" kp="{kp}"/>', "SubTree: 'Visit' would contain itself"),
        (
            '<ObstacleWait wait_s="4"/>',
            '<ObstacleWait name="W"/><ObstacleWait name="W"/>',
            "two nodes named 'W' in the same place",
        ),
    ],
)
def test_a_mistake_is_one_line_with_file_line_node_and_port(tmp_path, default_xml, old, new, wanted):
    """Each way a tree file can be wrong: file:line: error: node port: what would be right."""
    assert old in default_xml
    xml = default_xml.replace(old, new, 1)
    line = default_xml[: default_xml.index(old)].count("\n") + 1
    message = error_of(tmp_path, xml)
    assert message.startswith(f"tree.xml:{line}: error: ") and wanted in message and "\n" not in message


@pytest.mark.parametrize(
    ("old", "new", "wanted"),
    [
        ('<SubTree ID="Visit" name="Visit a" kp="a"/>', "", "no visit of 'a': every key point needs one"),
        (' kp="a"/>', ' kp="b"/>', "a second visit of 'b'"),
        ('<MissionSequence name="Visits">', '<MissionSequence name="Visits"><NoFault/>', "holds only visits"),
        ("<MissionSequence", "<Sequence", "the main tree needs one MissionSequence holding the visits (it has 0)"),
    ],
)
def test_the_visits_are_the_missions_key_points(tmp_path, default_xml, old, new, wanted):
    """One visit per key point, each a SubTree with its kp, under the main tree's one MissionSequence."""
    xml = default_xml.replace(old, new, 1)
    if old == "<MissionSequence":
        xml = xml.replace("</MissionSequence>", "</Sequence>")
    assert wanted in error_of(tmp_path, xml)


def test_visits_follow_the_order_asked(tmp_path, default_xml):
    """On a resume the tree holds the remaining visits only, in their order, whatever the file's."""
    (tmp_path / "tree.xml").write_text(default_xml)
    (tmp_path / "own.yaml").write_text(MISSION + "tree: tree.xml\n")
    mission = load_mission(tmp_path / "own.yaml")
    bb.reset(mission)
    root = create_mission_tree(mission, ["b", "home"])
    assert mission_visits(root).order == ["b", "home"]
    assert [c.name for c in mission_visits(root).children] == ["Visit b", "Visit home"]


def test_names_fill_in_the_subtree_ports(tmp_path, default_xml):
    """{kp} in a name is the visit's key point; a node without a name gets its own (PlanPath: 'Plan path to a')."""
    xml = default_xml.replace("<AtKeyPoint ", '<AtKeyPoint name="Arrived at {kp} yet?" ')
    names = [n.name for n in with_tree(tmp_path, xml).iterate()]
    assert "Arrived at a yet?" in names and "Plan path to a" in names and "Follow leg to home" in names


def test_the_default_document_is_valid_for_every_recovery_list():
    """A caller's recoveries (classes) become the Find a way children of the default document."""
    from btnav.behaviours import TryLeft, TryRight
    from btnav.testing import make_mission

    mission = make_mission()
    bb.reset(mission)
    doc = mission_document(mission, list(mission.keypoints), (TryLeft, TryRight))
    root = build_tree(doc, mission, node_types((TryLeft, TryRight)))
    find = next(n for n in root.iterate() if n.name == "Find a way")
    assert [c.name for c in find.children] == ["Try left", "Try right"]
