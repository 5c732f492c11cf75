"""The port diagram of a block as a small self-contained SVG picture (no external program).

A box with the block type in the middle and its ports on the two sides, each port a marker
with its name and domain next to it:

- left: the first conserving port (the base, the input shaft, the only port) and the signal
  inputs;
- right: the other conserving ports and the signal outputs.

Conserving ports are squares (rotational blue, translational green), signal inputs
triangles pointing into the box, signal outputs triangles pointing out of it.  The picture
depends only on the block's name and ports, so it is deterministic; the text is escaped.
"""

from xml.sax.saxutils import escape

COLOURS = {"rotational": "#1f5fa8", "translational": "#2e7d32", "signal in": "#b35c00",
           "signal out": "#7b3f9e"}
ROW = 34            # vertical distance between two ports on one side
PAD = 22            # space above the first and below the last port
CHAR = 7.2          # width of a character of the 12 px labels, a generous estimate
MARK = 6            # half size of a port marker


def sides(ports):
    """``(left, right)``: the ports drawn on each side of the box, in declaration order."""
    conserving = [p for p in ports if p.get("domain") in ("rotational", "translational")]
    left, right = [], []
    for port in ports:
        domain = port.get("domain")
        if domain == "signal in" or (conserving and port is conserving[0]):
            left.append(port)
        else:
            right.append(port)
    return left, right


def _label_width(port):
    return CHAR * max(len(str(port.get("name", ""))), len(str(port.get("domain", ""))) * 0.8)


def _marker(x, y, domain, side):
    colour = COLOURS.get(domain, "#555555")
    if domain in ("rotational", "translational"):
        return (f'<rect x="{x - MARK:g}" y="{y - MARK:g}" width="{2 * MARK}" height="{2 * MARK}" '
                f'fill="{colour}"/>')
    # inputs point into the box, outputs out of it
    inward = (domain == "signal in") == (side == "left")
    tip, back = (x + MARK, x - MARK) if inward else (x - MARK, x + MARK)
    return (f'<polygon points="{back:g},{y - MARK:g} {tip:g},{y:g} {back:g},{y + MARK:g}" '
            f'fill="{colour}"/>')


def svg(type_name, ports, marker=""):
    """The SVG text of the diagram; ``marker`` (an XML comment) is written first."""
    left, right = sides(ports)
    rows = max(len(left), len(right), 1)
    box_height = 2 * PAD + ROW * (rows - 1)
    title_width = CHAR * 1.25 * len(type_name) + 40
    box_width = max(160.0, title_width)
    margin_left = max([_label_width(p) for p in left] + [0.0]) + 3 * MARK + 12
    margin_right = max([_label_width(p) for p in right] + [0.0]) + 3 * MARK + 12
    width = margin_left + box_width + margin_right
    top = 10
    height = box_height + 2 * top
    x0, x1 = margin_left, margin_left + box_width
    out = [marker] if marker else []
    out.append(f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" '
               f'height="{height:.0f}" viewBox="0 0 {width:.0f} {height:.0f}" '
               f'font-family="Helvetica, Arial, sans-serif">')
    out.append(f"<title>{escape(type_name)}: ports</title>")
    out.append(f'<rect x="{x0:g}" y="{top}" width="{box_width:g}" height="{box_height}" rx="6" '
               f'fill="#f5f5f5" stroke="#333333" stroke-width="1.5"/>')
    out.append(f'<text x="{(x0 + x1) / 2:g}" y="{top + box_height / 2 + 5:g}" font-size="15" '
               f'font-weight="bold" text-anchor="middle" fill="#222222">'
               f"{escape(type_name)}</text>")
    for side, members, x in (("left", left, x0), ("right", right, x1)):
        first = top + PAD + (ROW * (rows - len(members))) / 2
        for index, port in enumerate(members):
            y = first + ROW * index
            domain = str(port.get("domain", ""))
            out.append(_marker(x, y, domain, side))
            anchor, text_x = ("end", x - 2 * MARK) if side == "left" else ("start", x + 2 * MARK)
            out.append(f'<text x="{text_x:g}" y="{y + 1:g}" font-size="12" '
                       f'text-anchor="{anchor}" fill="#222222">'
                       f'{escape(str(port.get("name", "")))}</text>')
            out.append(f'<text x="{text_x:g}" y="{y + 12:g}" font-size="9" '
                       f'text-anchor="{anchor}" fill="{COLOURS.get(domain, "#555555")}">'
                       f"{escape(domain)}</text>")
    out.append("</svg>")
    return "\n".join(out) + "\n"
