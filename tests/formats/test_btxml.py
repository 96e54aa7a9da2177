"""BehaviorTree.CPP XML files: elements with their lines, one-line errors, the document's rules, and writing."""

from __future__ import annotations

import pytest

from btnav.errors import MissionError
from btnav.formats.btxml import Document, Element, format_xml, parse_xml

GOOD = b"""<?xml version="1.0"?>
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="s">
      <SubTree ID="Other" kp="a"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Other">
    <NoFault/>
  </BehaviorTree>
  <TreeNodesModel><Action ID="X"><input_port name="p">what p is</input_port></Action></TreeNodesModel>
</root>
"""


def error(data: bytes) -> str:
    with pytest.raises(MissionError) as info:
        Document.read(data, "t.xml")
    return str(info.value)


def test_elements_keep_their_lines_attributes_and_text():
    """Each element knows its line; attributes keep their order; text is stripped."""
    doc = Document.read(GOOD, "t.xml")
    assert doc.main_id == "Main" and list(doc.trees) == ["Main", "Other"]
    sub = doc.trees["Main"].children[0].children[0]
    assert (sub.tag, sub.attrib, sub.line) == ("SubTree", {"ID": "Other", "kp": "a"}, 5)
    port = next(doc.root.find_all("TreeNodesModel")).children[0].children[0]
    assert port.text == "what p is"


def test_a_syntax_error_is_one_line_with_line_and_column():
    """Broken XML names the file, line and column, on one line."""
    message = error(b'<root BTCPP_format="4">\n  <BehaviorTree ID="M">\n</root>\n')
    assert message == "t.xml:3:3: error: not well-formed XML: mismatched tag"


def test_a_doctype_is_refused():
    """No DOCTYPE, so no entities (and no entity expansion bombs)."""
    data = b'<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaa">]>\n<root BTCPP_format="4"/>'
    assert "a DOCTYPE is not allowed" in error(data)


@pytest.mark.parametrize(
    ("data", "wanted"),
    [
        (b"<tree/>", 't.xml:1: error: the document element is <tree>; a tree file starts <root BTCPP_format="4">'),
        (b"<root/>", "BTCPP_format is missing; btnav reads BehaviorTree.CPP v4"),
        (b'<root BTCPP_format="3"/>', "BTCPP_format is '3'"),
        (b'<root BTCPP_format="4"><BehaviorTree><A/></BehaviorTree></root>', "a <BehaviorTree> needs an ID"),
        (
            b'<root BTCPP_format="4">\n<BehaviorTree ID="M"><A/></BehaviorTree>\n'
            b'<BehaviorTree ID="M"><A/></BehaviorTree></root>',
            "t.xml:3: error: a second <BehaviorTree ID='M'>",
        ),
        (b'<root BTCPP_format="4"><BehaviorTree ID="M"><A/><B/></BehaviorTree></root>', "must hold exactly one node"),
        (b'<root BTCPP_format="4"><include path="x.xml"/></root>', "<include> is not supported"),
        (b'<root BTCPP_format="4"><Sequence/></root>', "<Sequence> does not belong in <root>"),
        (
            b'<root BTCPP_format="4"><BehaviorTree ID="A"><X/></BehaviorTree>'
            b'<BehaviorTree ID="B"><X/></BehaviorTree></root>',
            "main_tree_to_execute is missing",
        ),
        (
            b'<root BTCPP_format="4" main_tree_to_execute="C"><BehaviorTree ID="A"><X/></BehaviorTree></root>',
            "main_tree_to_execute 'C' is not a <BehaviorTree> ID (there are: A)",
        ),
    ],
)
def test_document_rules(data, wanted):
    """What a BT.CPP v4 document must be, each broken rule one line at the element it concerns."""
    assert wanted in error(data)


def test_a_single_tree_needs_no_main_tree_attribute():
    """With one BehaviorTree, it is the main one."""
    assert Document.read(b'<root BTCPP_format="4"><BehaviorTree ID="A"><X/></BehaviorTree></root>', "t").main_id == "A"


def test_writing_escapes_and_reads_back():
    """format_xml escapes attribute values and text; what it writes parses to the same elements."""
    tree = Element("root", {"a": 'x "&" <y>\n'}, [Element("p", {"n": "1"}, text="a < b & c"), Element("q")])
    text = format_xml(tree)
    assert text.startswith('<?xml version="1.0" encoding="UTF-8"?>\n<root a="x &quot;&amp;&quot; &lt;y&gt;&#10;">')
    back = parse_xml(text.encode(), "t")
    assert back.attrib == tree.attrib and [(c.tag, c.attrib, c.text) for c in back.children] == [
        ("p", {"n": "1"}, "a < b & c"),
        ("q", {}, ""),
    ]
