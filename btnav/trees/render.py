"""A tree as text (ASCII / unicode), Graphviz dot, an SVG / PNG picture drawn by Graphviz's ``dot``, or
BehaviorTree.CPP XML (``trees/export.py``: Groot2, and a mission's ``tree:``).

Node names are printed as they are (py_trees' own dot export appends ``*`` to repeated names), every
label is plain text in a font Graphviz has (no circled-M glyph that renders as an empty box), the
picture carries a legend, and visits that are not running can be collapsed into one box each.
"""

from __future__ import annotations

import shutil
import subprocess
import textwrap
from collections.abc import Iterator
from dataclasses import dataclass

import py_trees
from py_trees.common import Status

from btnav.errors import RenderError
from btnav.trees.export import tree_xml

FORMATS = ("ascii", "unicode", "dot", "svg", "png", "xml")
GRAPHVIZ_HINT = "Graphviz's 'dot' program is needed for svg/png: install it with 'apt-get install graphviz'"
#: With more visits than this, ``collapse=None`` (auto) collapses the ones that are not running.
AUTO_COLLAPSE_VISITS = 6
FONT = "Helvetica,Arial,sans-serif"

Behaviour = py_trees.behaviour.Behaviour


def node_kind(node: Behaviour) -> str:
    """sequence, selector, parallel, decorator, condition (a leaf whose name asks: 'At c?') or action."""
    if isinstance(node, py_trees.composites.Sequence):
        return "sequence"
    if isinstance(node, py_trees.composites.Selector):
        return "selector"
    if isinstance(node, py_trees.composites.Parallel):
        return "parallel"
    if isinstance(node, py_trees.decorators.Decorator):
        return "decorator"
    return "condition" if node.name.endswith("?") else "action"


def has_memory(node: Behaviour) -> bool:
    return bool(getattr(node, "memory", False))


def blackboard_lines(root: Behaviour) -> list[str]:
    """One line per behaviour that touches the blackboard: what it reads and writes."""
    lines = []
    for node in root.iterate():
        reads, writes = _access(node)
        if reads or writes:
            lines.append(f"{node.name}: reads {', '.join(reads) or '-'}; writes {', '.join(writes) or '-'}")
    return list(dict.fromkeys(lines))


def _access(node: Behaviour) -> tuple[list[str], list[str]]:
    clients = node.blackboards
    return sorted({k for c in clients for k in c.read}), sorted({k for c in clients for k in c.write})


@dataclass(frozen=True)
class Row:
    """One node as drawn: its depth, and how many nodes below it are hidden (collapsed)."""

    node: Behaviour
    depth: int
    hidden: int


def _count_below(node: Behaviour) -> int:
    return sum(1 + _count_below(c) for c in node.children)


def visits_of(root: Behaviour) -> list[Behaviour]:
    """The visits of a mission tree (the MissionSequence's children); a tree of another shape: the root's."""
    from btnav.trees.mission import mission_visits

    try:
        return list(mission_visits(root).children)
    except ValueError:
        return list(root.children)


def collapsed_visits(root: Behaviour, collapse: bool | None) -> set[int]:
    """The ids of the visits to draw folded: those not running (all but the first pending one when none
    runs). ``collapse=None`` folds only trees with more than :data:`AUTO_COLLAPSE_VISITS` visits."""
    visits = visits_of(root)
    if not collapse and not (collapse is None and len(visits) > AUTO_COLLAPSE_VISITS):
        return set()
    keep = next((v for v in visits if v.status == Status.RUNNING), None)
    keep = keep or next((v for v in visits if v.status != Status.SUCCESS), None)
    return {id(v) for v in visits if v is not keep and v.children}


def rows(root: Behaviour, collapse: bool | None = False) -> Iterator[Row]:
    """The tree in drawing order (pre-order), folded visits without their children."""
    folded = collapsed_visits(root, collapse)
    todo = [(root, 0)]
    while todo:
        node, depth = todo.pop()
        if id(node) in folded:
            yield Row(node, depth, _count_below(node))
            continue
        yield Row(node, depth, 0)
        todo.extend((child, depth + 1) for child in reversed(node.children))


# --- text ----------------------------------------------------------------------------------------------

ASCII = {
    "sequence": ("[-]", "{-}"),
    "selector": ("[o]", "{o}"),
    "parallel": ("/_/", "/_/"),
    "decorator": ("-^-", "-^-"),
    "action": ("-->", "-->"),
    "condition": ("-?-", "-?-"),
    Status.SUCCESS: "o",
    Status.FAILURE: "x",
    Status.RUNNING: "*",
    Status.INVALID: "-",
}
UNICODE = {
    "sequence": ("→", "⇒"),
    "selector": ("?", "⁇"),
    "parallel": ("⇉", "⇉"),
    "decorator": ("◇", "◇"),
    "action": ("•", "•"),
    "condition": ("◦", "◦"),
    Status.SUCCESS: "✓",
    Status.FAILURE: "✗",
    Status.RUNNING: "●",
    Status.INVALID: "○",
}
TEXT_LEGEND = {
    "ascii": "[-] sequence  {-} sequence with memory  [o] selector  {o} selector with memory  -^- decorator  "
    "--> action  -?- condition",
    "unicode": "→ sequence  ⇒ sequence with memory  ? selector  ⁇ selector with memory  ◇ decorator  • action  "
    "◦ condition",
}
STATUS_LEGEND = {
    "ascii": "status: * running  o success  x failure  - not ticked",
    "unicode": "status: ● running  ✓ success  ✗ failure  ○ not ticked",
}


def text_tree(root: Behaviour, fmt: str = "ascii", *, status: bool = False, collapse: bool | None = False) -> str:
    """The tree one node a line, indented, with a kind symbol (and a status mark) before each name."""
    symbols = UNICODE if fmt == "unicode" else ASCII
    out = []
    for row in rows(root, collapse):
        node = row.node
        mark = symbols[node_kind(node)][has_memory(node)]
        line = f"{'    ' * row.depth}{mark} {node.name}"
        if status:
            line = f"{'    ' * row.depth}{symbols[node.status]} {mark} {node.name}"
            if node.feedback_message and node.feedback_message != node.name:
                line += f" -- {node.feedback_message}"
        if row.hidden:
            line += f" (+{row.hidden} below)"
        out.append(line)
    legend = TEXT_LEGEND[fmt if fmt == "unicode" else "ascii"]
    if status:
        legend += "\n" + STATUS_LEGEND[fmt if fmt == "unicode" else "ascii"]
    return "\n".join(out) + "\n\n" + legend + "\n"


# --- dot -------------------------------------------------------------------------------------------------

#: kind -> Graphviz shape, fill, border; a double border marks a composite with memory.
STYLE = {
    "sequence": ("box", "#ffe8cc", "#d9480f"),
    "selector": ("octagon", "#d0ebff", "#1864ab"),
    "parallel": ("parallelogram", "#e5dbff", "#5f3dc4"),
    "decorator": ("hexagon", "#d3f9d8", "#2b8a3e"),
    "action": ("ellipse", "#f1f3f5", "#495057"),
    "condition": ("ellipse", "#ffffff", "#495057"),
}
STATUS_COLOURS = {Status.RUNNING: "#1c7ed6", Status.SUCCESS: "#2f9e44", Status.FAILURE: "#e03131"}
LEGEND = (
    ("sequence", "Sequence: children in order,\nall must succeed"),
    ("selector", "Selector: the first child\nthat succeeds"),
    ("decorator", "Decorator: changes its\nchild's result"),
    ("action", "Action"),
    ("condition", "Condition (asks)"),
)


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _html(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")


def _label(node: Behaviour, hidden: int, status: bool, blackboard: bool) -> str:
    lines = [_html(node.name)]
    small = []
    if hidden:
        small.append(f"+{hidden} below (collapsed)")
    if status and node.feedback_message and node.feedback_message != node.name:
        small.extend(textwrap.wrap(node.feedback_message, 38))
    if blackboard:
        reads, writes = _access(node)
        if reads:
            small.extend(textwrap.wrap("reads " + ", ".join(k.lstrip("/") for k in reads), 44))
        if writes:
            small.extend(textwrap.wrap("writes " + ", ".join(k.lstrip("/") for k in writes), 44))
    text = lines[0] + "".join(f'<br/><font point-size="8" color="#495057">{_html(s)}</font>' for s in small)
    return f"<{text}>"


#: More folded visits side by side than this are drawn as one table, four to a row.
GROUP_FOLDED = 3


def _group_label(group: list[Row], status: bool) -> str:
    """Folded visits in a table, in order, four to a row, each with how many nodes it hides."""
    shape, fill, border = STYLE["sequence"]
    cells = []
    for row in group:
        colour = STATUS_COLOURS.get(row.node.status, border) if status else border
        cells.append(
            f'<td bgcolor="{fill}" color="{colour}" style="dashed">{_html(row.node.name)}'
            f'<br/><font point-size="8" color="#495057">+{row.hidden} below</font></td>'
        )
    table = "".join("<tr>" + "".join(cells[k : k + 4]) + "</tr>" for k in range(0, len(cells), 4))
    return (
        f'<<table border="0" cellborder="1" cellspacing="4" cellpadding="4">'
        f'<tr><td colspan="4" border="0"><font point-size="9" color="#495057">{len(group)} visits, '
        f"collapsed (in order)</font></td></tr>{table}</table>>"
    )


def dot_tree(root: Behaviour, *, status: bool = False, collapse: bool | None = False, blackboard: bool = False) -> str:
    """Graphviz dot: one node per behaviour (plain names), shapes by kind, a legend beside the tree."""
    number: dict[int, int] = {}
    out = [
        f"digraph {_quote('btnav tree: ' + root.name)} {{",
        f'  graph [rankdir=TB, nodesep=0.2, ranksep=0.4, fontname="{FONT}", fontsize=12, bgcolor="white"];',
        f'  node [fontname="{FONT}", fontsize=11, style=filled, penwidth=1.3, margin="0.12,0.05"];',
        '  edge [color="#868e96", arrowsize=0.6];',
    ]
    parents: list[tuple[Behaviour, int]] = []
    groups: list[tuple[int, list[Row]]] = []  # runs of folded visits drawn as one table
    run: list[Row] = []

    def flush() -> None:
        if len(run) > GROUP_FOLDED:
            i = len(number) + len(groups) + 100000
            groups.append((i, list(run)))
            for r in run:
                number[id(r.node)] = i
        else:
            for r in run:
                emit(r)
        run.clear()

    def emit(row: Row) -> None:
        node = row.node
        i = number[id(node)] = len(number)
        shape, fill, border = STYLE[node_kind(node)]
        style = "filled,dashed" if row.hidden else "filled"
        if status and node.status in STATUS_COLOURS:
            border = STATUS_COLOURS[node.status]
        extra = ", peripheries=2" if has_memory(node) else ""
        out.append(
            f"  n{i} [label={_label(node, row.hidden, status, blackboard)}, shape={shape}, "
            f'fillcolor="{fill}", color="{border}", style="{style}"{extra}];'
        )
        parents.append((node, i))

    for row in rows(root, collapse):
        if row.hidden and (not run or run[-1].depth == row.depth):
            run.append(row)  # folded visits side by side, siblings in pre-order
            continue
        flush()
        if row.hidden:
            run.append(row)
            continue
        emit(row)
    flush()
    for i, group in groups:
        out.append(f"  n{i} [label={_group_label(group, status)}, shape=plain, style=solid];")
    edges = set()
    for node, i in parents:
        for child in node.children:
            if id(child) in number and (i, number[id(child)]) not in edges:
                edges.add((i, number[id(child)]))
                out.append(f"  n{i} -> n{number[id(child)]};")
    out.append('  subgraph cluster_legend { label="Legend"; fontsize=10; style="rounded,dashed"; color="#adb5bd";')
    for k, (kind, text) in enumerate(LEGEND):
        shape, fill, border = STYLE[kind]
        out.append(
            f'    legend{k} [label={_quote(text)}, shape={shape}, fillcolor="{fill}", color="{border}", fontsize=9];'
        )
    out.append(
        '    legend_memory [label="double border:\\nremembers the running child", shape=box, peripheries=2, '
        'fillcolor="#ffffff", color="#495057", fontsize=9];'
    )
    names = [f"legend{k}" for k in range(len(LEGEND))] + ["legend_memory"]
    if status:
        for k, (st, colour) in enumerate(STATUS_COLOURS.items()):
            out.append(
                f'    legend_status{k} [label="border: {st.value.lower()}", shape=box, fillcolor="#ffffff", '
                f'color="{colour}", penwidth=2.5, fontsize=9];'
            )
            names.append(f"legend_status{k}")
    out.append(f"    {' -> '.join(names)} [style=invis];  // one above the other")
    out.append("  }")
    out.append("}")
    return "\n".join(out) + "\n"


def render(
    root: Behaviour, fmt: str, *, blackboard: bool = False, status: bool = False, collapse: bool | None = False
) -> str | bytes:
    """The tree in ``fmt`` (one of FORMATS): text for ascii/unicode/dot/svg/xml, bytes for png."""
    if fmt == "xml":
        return tree_xml(root)
    if fmt in ("ascii", "unicode"):
        text = text_tree(root, fmt, status=status, collapse=collapse)
        if blackboard:
            text += "\nBlackboard access:\n" + "\n".join(f"  {line}" for line in blackboard_lines(root)) + "\n"
        return text
    dot = dot_tree(root, status=status, collapse=collapse, blackboard=blackboard)
    if fmt == "dot":
        return dot
    exe = shutil.which("dot")
    if exe is None:
        raise RenderError(GRAPHVIZ_HINT)
    done = subprocess.run([exe, f"-T{fmt}"], input=dot.encode(), capture_output=True, check=False)
    if done.returncode != 0:
        raise RenderError(f"dot failed: {done.stderr.decode(errors='replace').strip().splitlines()[-1:]}")
    return done.stdout.decode() if fmt == "svg" else done.stdout
