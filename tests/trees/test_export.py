"""The tree as BehaviorTree.CPP XML: what Groot2 needs (TreeNodesModel, v4 root, the Visit template), and the
round trip of every shipped mission: the export loads back to the same tree and runs to the same report."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import pytest

from btnav import api
from btnav import blackboard as bb
from btnav.formats.btxml import Document
from btnav.formats.mission import BehaviourConfig, load_mission
from btnav.testing import make_mission
from btnav.trees.export import tree_xml
from btnav.trees.mission import create_mission_tree
from btnav.trees.nodes import BEHAVIOURS, tag_of
from tests.helpers import MISSIONS
from tests.trees.test_build import shape

SHIPPED = sorted(p.name for p in MISSIONS.glob("*.yaml"))


def exported(mission_path: Path) -> str:
    mission = load_mission(mission_path)
    bb.reset(mission)
    return tree_xml(create_mission_tree(mission))


def test_a_btcpp_v4_document_with_one_visit_template():
    """<root BTCPP_format="4" main_tree_to_execute=...>, the visits as SubTree instances of one Visit template."""
    doc = Document.read(exported(MISSIONS / "paper.yaml").encode(), "paper")
    assert doc.root.attrib == {"BTCPP_format": "4", "main_tree_to_execute": "Mission"} and list(doc.trees) == [
        "Mission",
        "Visit",
    ]
    visits = [e for e in _walk(doc.trees["Mission"]) if e.tag == "SubTree"]
    assert {v.attrib["ID"] for v in visits} == {"Visit"} and visits[-1].attrib["kp"] == "home"
    template = list(_walk(doc.trees["Visit"]))
    assert {e.attrib.get("kp") for e in template if e.tag in ("PlanPath", "AtKeyPoint", "MarkVisited")} == {"{kp}"}


def test_the_model_declares_btnavs_nodes_with_the_missions_values():
    """Every btnav node type and its ports (typed, documented, the mission's value as default); BT.CPP's
    own nodes are not redeclared; the Visit subtree declares its kp port."""
    mission = dataclasses.replace(make_mission(), behaviour=BehaviourConfig(obstacle_wait_s=7.5, forward_pwm=0.45))
    bb.reset(mission)
    doc = Document.read(tree_xml(create_mission_tree(mission)).encode(), "m")
    model = {e.attrib["ID"]: e for e in next(doc.root.find_all("TreeNodesModel")).children}
    assert set(model) == {tag_of(cls) for cls, _ in BEHAVIOURS} | {"MissionSequence", "Visit"}
    assert model["NoFault"].tag == "Condition" and model["MissionSequence"].tag == "Control"
    ports = {p.attrib["name"]: p for p in model["ObstacleWait"].children}
    assert ports["wait_s"].attrib == {"name": "wait_s", "type": "double", "default": "7.5"}
    assert "obstacle_wait_s" in ports["wait_s"].text
    assert {p.attrib["name"]: p.attrib.get("default") for p in model["DriveOneCell"].children}["pwm"] == "0.45"
    assert [(p.attrib["name"], p.attrib["type"]) for p in model["Visit"].children] == [("kp", "std::string")]
    assert model["Visit"].tag == "SubTree"


def test_every_used_port_is_declared():
    """What Groot2 checks: each attribute of a btnav node is a port its model declares."""
    doc = Document.read(exported(MISSIONS / "mall.yaml").encode(), "mall")
    declared = next(doc.root.find_all("TreeNodesModel")).children
    model = {e.attrib["ID"]: {p.attrib["name"] for p in e.children} for e in declared}
    for tree in doc.trees.values():
        for e in _walk(tree):
            if e.tag in model and e.tag != "Visit":
                assert set(e.attrib) - {"name"} <= model[e.tag], e.tag


@pytest.mark.parametrize("name", SHIPPED)
def test_the_export_of_each_shipped_mission_loads_back(tmp_path, name):
    """missions/*.yaml: the export, named by tree:, builds the same nodes, names and ports; it exports the same."""
    shutil.copytree(MISSIONS, tmp_path, dirs_exist_ok=True)
    xml = exported(tmp_path / name)
    (tmp_path / "exported.xml").write_text(xml)
    own = tmp_path / f"own-{name}"
    own.write_text((tmp_path / name).read_text() + "\ntree: exported.xml\n")
    default, mine = load_mission(tmp_path / name), load_mission(own)
    bb.reset(default)
    expected = shape(create_mission_tree(default))
    bb.reset(mine)
    root = create_mission_tree(mine)
    assert shape(root) == expected
    assert tree_xml(root) == xml


@pytest.mark.parametrize(
    ("name", "scenario", "status"),
    [
        ("paper.yaml", "noisy.yaml", "success"),
        ("mall.yaml", "mall-crowd.yaml", "success"),
        ("restaurant.yaml", "faults.yaml", "failure"),  # its ultrasonic is silent for 5 s: a sensor fault
    ],
)
def test_the_export_runs_to_the_same_report(tmp_path, name, scenario, status):
    """On the simulator, a shipped mission run with its exported tree gives the default tree's report."""
    shutil.copytree(MISSIONS, tmp_path, dirs_exist_ok=True)
    (tmp_path / "exported.xml").write_text(exported(tmp_path / name))
    own = tmp_path / f"own-{name}"
    own.write_text((tmp_path / name).read_text() + "\ntree: exported.xml\n")
    world = tmp_path / "scenarios" / scenario
    default = api.run_mission(tmp_path / name, scenario=world, seed=3, trace=tmp_path / "a.jsonl")
    mine = api.run_mission(own, scenario=world, seed=3, trace=tmp_path / "b.jsonl")
    assert mine.as_json() == default.as_json() and default.status == status


@pytest.mark.slow
def test_the_warehouse_export_runs_to_the_same_report_with_replans(tmp_path):
    """The warehouse in noisy weather with pallets in the first aisles (waits and replans on the way): the
    same report either way."""
    shutil.copytree(MISSIONS, tmp_path, dirs_exist_ok=True)
    (tmp_path / "exported.xml").write_text(exported(tmp_path / "warehouse.yaml"))
    own = tmp_path / "own.yaml"
    own.write_text((tmp_path / "warehouse.yaml").read_text() + "\ntree: exported.xml\n")
    world = tmp_path / "scenarios" / "pallets.yaml"
    pallets = "obstacles:\n  - {cell: [61, 6], from_s: 0, to_s: 600}\n  - {cell: [44, 16], from_s: 0, to_s: 600}\n"
    world.write_text((tmp_path / "scenarios" / "noisy.yaml").read_text() + pallets)
    default = api.run_mission(tmp_path / "warehouse.yaml", scenario=world, seed=1)
    mine = api.run_mission(own, scenario=world, seed=1)
    assert mine.as_json() == default.as_json() and default.replans > 0


def _walk(element):  # type: ignore[no-untyped-def]
    yield element
    for child in element.children:
        yield from _walk(child)


def test_py_trees_own_parser_reads_an_export(tmp_path):
    """parse_behaviour_tree_xml on an exported file, with btnav's registry, builds btnav's nodes."""
    from py_trees.parsers.behaviour_tree_xml import parse_behaviour_tree_xml

    from btnav.behaviours import ObstacleWait
    from btnav.trees.nodes import node_registry

    (tmp_path / "mall.xml").write_text(exported(MISSIONS / "mall.yaml"))
    mission = load_mission(MISSIONS / "mall.yaml")
    root = parse_behaviour_tree_xml(str(tmp_path / "mall.xml"), node_registry=node_registry(mission))
    waits = [n for n in root.iterate() if isinstance(n, ObstacleWait)]
    assert len(waits) == len(mission.keypoints) and {w.port("wait_s") for w in waits} == {5.0}
