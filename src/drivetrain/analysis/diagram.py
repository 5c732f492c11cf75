"""The network diagram of a model as SVG text: blocks, their ports and the connections.

Layout, all in Python (no external program): blocks are boxes placed in columns by their
distance (in connection lines) from the first block, each column in the order the blocks were
found; every connection line is a small dot (a node or signal net) at the mean position of the
ports it joins, and a line runs from each of those ports to its dot.  A port sits on the side
of its box that faces its connection; conserving nodes are drawn solid, signal nets dashed.
"""

import html

from ..core.ports import SignalIn, SignalOut

BOX_WIDTH, BOX_HEIGHT, PORT_GAP = 150, 34, 16
COLUMN_GAP, ROW_GAP, MARGIN = 110, 30, 20
BLOCK_FILL = "#dbe8f7"
BLOCK_STROKE = "#2b5d8c"
NODE_COLOUR = "#333333"
SIGNAL_COLOUR = "#b5651d"


def network_svg(model):
    """SVG text of the top level of ``model``: its blocks (subsystems as one box each), ports
    and connection lines."""
    blocks = list(model.blocks)
    lines = [tuple(line) for line in model.connections]
    columns = _columns(blocks, lines)
    column_of = {name: k for k, members in enumerate(columns) for name in members}
    left_edge = {name: MARGIN + column_of[name] * (BOX_WIDTH + COLUMN_GAP) for name in blocks}
    # a line's dot sits at the mean of its blocks' centres; the side a port is drawn on (the
    # one facing its dot) depends on the columns only, the boxes' heights on those sides
    owner = [[p.split(".", 1)[0] for p in line] for line in lines]
    dot_x = [sum(left_edge[b] + BOX_WIDTH / 2 for b in members) / len(members)
             for members in owner]
    sides = {name: {"left": [], "right": []} for name in blocks}
    for line, x in zip(lines, dot_x):
        for port in line:
            block, name = port.split(".", 1)
            side = "right" if x >= left_edge[block] + BOX_WIDTH / 2 else "left"
            if name not in sides[block][side]:
                sides[block][side].append(name)
    heights = {name: max(BOX_HEIGHT, 30 + PORT_GAP * max(len(v) for v in sides[name].values()))
               for name in blocks}
    tops = {}
    for members in columns:
        y = MARGIN
        for name in members:
            tops[name] = y
            y += heights[name] + ROW_GAP
    anchors = {}
    for name in blocks:
        for side, members in sides[name].items():
            for k, port in enumerate(members):
                px = left_edge[name] + (BOX_WIDTH if side == "right" else 0)
                anchors[(name, port)] = (px, tops[name] + 28 + k * PORT_GAP, side)
    dots = [(x, sum(tops[b] + heights[b] / 2 for b in members) / len(members))
            for x, members in zip(dot_x, owner)]
    boxes = {name: (left_edge[name], tops[name], sorted({p for v in sides[name].values()
                                                         for p in v})) for name in blocks}
    width = MARGIN * 2 + len(columns) * BOX_WIDTH + max(0, len(columns) - 1) * COLUMN_GAP
    height = MARGIN * 2 + max((boxes[n][1] + heights[n] for n in boxes), default=0)
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" class="network" width="{width}" '
             f'height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" '
             f'font-size="11">',
             f"<title>{html.escape(model.name)}: network diagram</title>"]
    for line, (dx, dy) in zip(lines, dots):
        signal = _is_signal(model, line)
        colour = SIGNAL_COLOUR if signal else NODE_COLOUR
        dash = ' stroke-dasharray="5,3"' if signal else ""
        for port in line:
            block, name = port.split(".", 1)
            px, py, _ = anchors[(block, name)]
            parts.append(f'<line x1="{px:.1f}" y1="{py:.1f}" x2="{dx:.1f}" y2="{dy:.1f}" '
                         f'stroke="{colour}" stroke-width="1.5"{dash}/>')
        parts.append(f'<circle cx="{dx:.1f}" cy="{dy:.1f}" r="3.5" fill="{colour}"/>')
    for name, (x, y, ports) in boxes.items():
        block = model.blocks[name]
        kind = block.type_name()
        parts.append(f'<g class="block"><rect x="{x}" y="{y}" width="{BOX_WIDTH}" '
                     f'height="{heights[name]}" rx="5" fill="{BLOCK_FILL}" '
                     f'stroke="{BLOCK_STROKE}" stroke-width="1.5"/>'
                     f'<text x="{x + BOX_WIDTH / 2}" y="{y + 14}" text-anchor="middle" '
                     f'font-weight="bold">{html.escape(name)}</text>'
                     f'<text x="{x + BOX_WIDTH / 2}" y="{y + heights[name] - 5}" '
                     f'text-anchor="middle" fill="#555" font-size="9"{_fit(kind)}>'
                     f'{html.escape(kind)}</text>')
        for port in ports:
            px, py, side = anchors[(name, port)]
            tx, anchor = (px - 7, "end") if side == "right" else (px + 7, "start")
            parts.append(f'<rect x="{px - 3}" y="{py - 3}" width="6" height="6" '
                         f'fill="{BLOCK_STROKE}"/><text x="{tx}" y="{py + 3}" '
                         f'text-anchor="{anchor}" font-size="9">{html.escape(port)}</text>')
        parts.append("</g>")
    parts.append("</svg>")
    return "\n".join(parts)


def _columns(blocks, lines):
    """Blocks in columns by their breadth-first distance from the first block (a group not
    connected to it starts again in the first column); columns keep the blocks' order."""
    neighbours = {name: [] for name in blocks}
    for line in lines:
        members = [p.split(".", 1)[0] for p in line]
        for a in members:
            for b in members:
                if a != b and b not in neighbours[a]:
                    neighbours[a].append(b)
    depth = {}
    for root in blocks:
        if root in depth:
            continue
        depth[root] = 0
        queue = [root]
        while queue:
            current = queue.pop(0)
            for other in neighbours[current]:
                if other not in depth:
                    depth[other] = depth[current] + 1
                    queue.append(other)
    columns = [[] for _ in range(max(depth.values(), default=-1) + 1)]
    for name in blocks:
        columns[depth[name]].append(name)
    return [c for c in columns if c]


def _fit(text, room=BOX_WIDTH - 40, per_character=5.0):
    """Squeeze a label that would run past its box into the room there is."""
    if len(text) * per_character <= room:
        return ""
    return f' textLength="{room}" lengthAdjust="spacingAndGlyphs"'


def _is_signal(model, line):
    """A signal net: its ports are signal ports of their blocks."""
    block, port = line[0].split(".", 1)
    component = model.blocks[block]
    declaration = component.port_declaration(port) if hasattr(component, "port_declaration") \
        else None
    return isinstance(declaration, (SignalIn, SignalOut))
