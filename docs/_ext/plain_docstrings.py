"""Read the project's docstrings as what they are: plain text written to be read next to the code.

They write |v| for a norm, a * b for a product, "name : what it is" rows for arguments and fields, an
indented block for an example or a formula, and now and then a heading underlined with dashes. In
reStructuredText the first two are markup (a substitution, emphasis), rows run together into one line, an
indented block straight after a line is an error, and a heading inside a docstring is not allowed. This
extension turns them into reStructuredText before numpydoc and autodoc read them:

- outside ``literals`` (also one that goes on over a line break), | and a * that is not part of *emphasis*
  are escaped, and so is the _ that ends a word (name_ is a link in RST) and a leading -x (an option list);
- "name : what it is" rows (two or more, or one with a hanging continuation) become a line block, a row a line;
- an indented block becomes a literal block ("::"), or a parsed literal when it holds ``literals`` (so that
  they show as code, not as backquotes), or, when it is a list, that list;
- a list item's text wrapped with a deeper indent stays in its item;
- doctest blocks (>>>) and blocks already marked "::" stay as they are written;
- an underlined heading becomes a rubric.

Nothing in the source changes; the docstrings stay as the code's readers see them.
"""

from __future__ import annotations

import re

_ITEM = re.compile(r"^(\s*)([-*+]|\d+[.)])\s+")
_UNDERLINE = re.compile(r"^\s*([-=~^])\1{2,}\s*$")
_ROW = re.compile(r"^\s*[^\s:][^:]{0,40}?\s:\s+\S")  # "name : what it is"
_EMPHASIS = re.compile(r"(?<![\w*\\])(\*\*?)(?=[^\s*])(.+?)(?<=[^\s*\\])\1(?![\w*])")


def _indent(line):
    return len(line) - len(line.lstrip())


def _escape_text(text):
    """Escape | * _ in text outside literals, keeping *emphasis* and **strong** pairs."""
    kept = []

    def keep(m):
        kept.append(m.group(0))
        return f"\x00{len(kept) - 1}\x00"

    text = _EMPHASIS.sub(keep, text)
    text = re.sub(r"(?<!\\)([|*])", r"\\\1", text)
    text = re.sub(r"(\w)_(?=\W|$)", r"\1\\_", text)  # name_ would be a link to "name"
    return re.sub("\x00(\\d+)\x00", lambda m: kept[int(m.group(1))], text)


def _escape(line, inside=False):
    """(line escaped, whether a ``literal`` is still open at its end): the literal state runs over lines."""
    parts = line.split("``")
    for k, part in enumerate(parts):
        if not (inside ^ (k % 2 == 1)):  # outside a literal
            parts[k] = _escape_text(part)
    inside = inside ^ (len(parts) % 2 == 0)
    out = "``".join(parts)
    if not inside and re.match(r"^\s*-\S", out):  # "-x  text" would be an option list
        out = re.sub(r"^(\s*)-", r"\1\\-", out)
    return out, inside


def _escape_item(line, inside):
    m = _ITEM.match(line)
    if m and not inside:
        text, inside = _escape(line[m.end():], inside)
        return line[: m.end()] + text, inside
    return _escape(line, inside)


def _block_end(lines, i, allowed):
    """The end of the indented block from i: up to the first non-blank line at ``allowed`` indent or less."""
    j, n = i, len(lines)
    while j < n and (not lines[j].strip() or _indent(lines[j]) > allowed):
        j += 1
    while j > i and not lines[j - 1].strip():
        j -= 1
    return j


def _rows_end(lines, i):
    """The end of a paragraph of "name : what it is" rows from i (rows at i's indent, and hanging lines), and
    whether it is one (two rows or more, or one with a hanging line)."""
    base, j, rows, hanging = _indent(lines[i]), i, 0, False
    while j < len(lines) and lines[j].strip():
        if _indent(lines[j]) == base and _ROW.match(lines[j]):
            rows += 1
        elif _indent(lines[j]) > base and j > i:
            hanging = True
        else:
            break
        j += 1
    return j, rows >= 2 or (rows == 1 and hanging)


def _blank_before(out):
    if out and out[-1].strip():
        out.append("")


def plain_to_rst(lines):
    """The lines of one docstring (already dedented by autodoc) as reStructuredText lines."""
    out = []
    allowed = 0  # the indent a paragraph line may have here (a list item's text continues indented)
    in_item = False  # the paragraph being read is a list item's
    inside = False  # a ``literal`` opened on an earlier line of the paragraph is still open
    i, n = 0, len(lines)
    while i < n:
        line = lines[i]
        if not line.strip():
            out.append(line)
            in_item, inside = False, False
            i += 1
            continue
        if line.lstrip().startswith(">>>"):  # a doctest block: as written, up to the next blank line
            _blank_before(out)
            while i < n and lines[i].strip():
                out.append(lines[i])
                i += 1
            continue
        if i + 1 < n and _UNDERLINE.match(lines[i + 1]) and len(lines[i + 1].strip()) >= len(line.strip()) > 0:
            _blank_before(out)
            out += [".. rubric:: " + _escape(line.strip())[0], ""]
            i += 2
            allowed, in_item = 0, False
            continue
        if _indent(line) > allowed and in_item and i > 0 and lines[i - 1].strip():
            text, inside = _escape(line.strip(), inside)  # an item's text wrapped deeper: still the item
            out.append(" " * allowed + text)
            i += 1
            continue
        if _indent(line) > allowed:  # an indented block
            j = _block_end(lines, i, allowed)
            block = lines[i:j]
            while out and not out[-1].strip():
                out.pop()
            marked = bool(out) and out[-1].rstrip().endswith("::")  # written for RST already
            if not marked and _ITEM.match(block[0]):  # an indented list: that list
                depth = min(_indent(b) for b in block if b.strip())
                out += [""] + [" " * allowed + b for b in plain_to_rst([b[depth:] for b in block])] + [""]
            elif not marked and any("``" in b for b in block):  # shown as code, its ``names`` as code too
                out += ["", ".. parsed-literal::", ""]
                state = False
                for b in block:
                    text, state = _escape(b, state)
                    out.append(("   " if b.strip() else "") + text)
                out.append("")
            else:
                # "::" on a line of its own (it shows nothing): numpydoc dedents a section that is all indented,
                # and this line keeps the block indented when it opens the extended summary
                out += ([""] if marked else ["", "::", ""]) + block + [""]
            i, in_item, inside = j, False, False
            continue
        if _ROW.match(line) and not inside:
            j, is_table = _rows_end(lines, i)
            if is_table:
                _blank_before(out)
                state = False
                for b in lines[i:j]:  # a row "| row", a hanging line continues it (indented past the bar)
                    text, state = _escape(b.strip(), state)
                    out.append(" " * _indent(line) + ("| " if _indent(b) == _indent(line) else "  ") + text)
                out.append("")
                i, in_item = j, False
                continue
        if in_item and _indent(line) < allowed and not _ITEM.match(line):
            _blank_before(out)  # the list ends here, without a blank line in the source
            in_item = False
        m = _ITEM.match(line)
        if m and not inside:
            allowed, in_item = len(m.group(0)), True
        elif not in_item:
            allowed = _indent(line)
        text, inside = _escape_item(line, inside)
        out.append(text)
        i += 1
    return out


def _process(app, what, name, obj, options, lines):
    lines[:] = plain_to_rst(list(lines))


def setup(app):
    app.connect("autodoc-process-docstring", _process, priority=100)  # before numpydoc (500)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
