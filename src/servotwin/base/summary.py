"""Short summaries of results, comparisons, equivalents and parameter sets: one line for
`repr`, a small table for a notebook's `_repr_html_`. A summary never prints a whole
array: a run of a million samples shows as its duration, final and peak."""

import html


def quantity(value, unit):
    """`value` [SI `unit`] in the unit an actuator engineer reads it in: 0.9 mm, 8 kN,
    50 ms (SI when there is no usual one)."""
    from .plots import SHOWN, SMALL, plain  # matplotlib on first summary, not on import

    small = SMALL.get(unit) if abs(value) < 1 else None  # 50 ms, but 2 s
    factor, shown = SHOWN.get(unit) or small or (1.0, unit)
    return f"{plain(float(f'{value * factor:.4g}'))} {shown}".rstrip()


def peak(values):
    """The signed value of largest magnitude."""
    import numpy as np

    return float(values[np.argmax(np.abs(values))]) if len(values) else 0.0


def table(rows, head):
    """An HTML table of `rows` (tuples of text) under the column names `head`; every
    cell escaped."""
    cells = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>"
                   for row in rows)
    return f"<table><thead><tr>{cells}</tr></thead><tbody>{body}</tbody></table>"


def block(title, rows, head=("", "")):
    """A titled HTML summary: a bold line, then the table."""
    return f"<div><strong>{html.escape(title)}</strong>{table(rows, head)}</div>"
