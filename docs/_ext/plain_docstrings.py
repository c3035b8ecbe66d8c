"""Read the project's docstrings as what they are: plain text written to be read next to the code.

They write |v| for a norm, a * b for a product, an indented block for an example or a table of names, and
now and then a heading underlined with dashes. In reStructuredText the first two are markup (a substitution,
emphasis), an indented block straight after a line is an error, and a heading inside a docstring is not
allowed. This extension turns them into reStructuredText before numpydoc and autodoc read them:

- outside ``literals``, | and * are escaped, and so is the _ that ends a word (name_ is a link in RST);
- an indented block (not a list item's continuation) becomes a literal block (a "::" line before it);
- an underlined heading becomes a rubric.

Nothing in the source changes; the docstrings stay as the code's readers see them.
"""

from __future__ import annotations

import re

_LITERAL = re.compile(r"(``.+?``)")
_ITEM = re.compile(r"^(\s*)([-*+]|\d+[.)])\s+")
_UNDERLINE = re.compile(r"^\s*([-=~^])\1{2,}\s*$")


def _indent(line):
    return len(line) - len(line.lstrip())


def _escape(line):
    parts = _LITERAL.split(line)
    for k in range(0, len(parts), 2):  # the even parts lie outside ``literals``
        parts[k] = re.sub(r"(?<!\\)([|*])", r"\\\1", parts[k])
        parts[k] = re.sub(r"(\w)_(?=\W|$)", r"\1\\_", parts[k])  # name_ would be a link to "name"
    return "".join(parts)


def _escape_item(line):
    m = _ITEM.match(line)
    if m and m.group(2) in "-*+":
        return line[: m.end()] + _escape(line[m.end():])
    return _escape(line)


def plain_to_rst(lines):
    """The lines of one docstring (already dedented by autodoc) as reStructuredText lines."""
    out = []
    allowed = 0  # the indent a paragraph line may have here (a list item's text continues indented)
    i, n = 0, len(lines)
    while i < n:
        line = lines[i]
        if not line.strip():
            out.append(line)
            i += 1
            continue
        if i + 1 < n and _UNDERLINE.match(lines[i + 1]) and len(lines[i + 1].strip()) >= len(line.strip()) > 0:
            out += [".. rubric:: " + _escape(line.strip()), ""]
            i += 2
            allowed = 0
            continue
        if _indent(line) > allowed:  # an indented block: keep it as it is written
            j = i
            while j < n and (not lines[j].strip() or _indent(lines[j]) > allowed):
                j += 1
            block = lines[i:j]
            while block and not block[-1].strip():
                block.pop()
            while out and not out[-1].strip():
                out.pop()
            # "::" on a line of its own (it shows nothing): numpydoc dedents a section that is all indented, and
            # this line keeps the block indented when it opens the extended summary
            marked = bool(out) and out[-1].rstrip().endswith("::")  # written for RST already
            out += ([""] if marked else ["", "::", ""]) + block + [""]
            i = j
            continue
        m = _ITEM.match(line)
        allowed = len(m.group(0)) if m else _indent(line)
        out.append(_escape_item(line))
        i += 1
    return out


def _process(app, what, name, obj, options, lines):
    lines[:] = plain_to_rst(list(lines))


def setup(app):
    app.connect("autodoc-process-docstring", _process, priority=100)  # before numpydoc (500)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
