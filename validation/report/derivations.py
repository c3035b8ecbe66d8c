"""Report section "derivations": every identity the lecture uses, proven with sympy, and the slides' errata.

Writes ``derivations.md`` beside the report. Remake: ``rigid report --only derivations`` (or ``rigid derive``).
"""

from __future__ import annotations

from .common import Section

KEY = "derivations"


def section(progress):
    import derivations

    progress("derivations")
    results = derivations.run_all()
    md = [
        "Every identity the lecture uses, proven with sympy on general symbols and, where `reference/` computes "
        "the same quantity, cross-checked against the code at random points. The full page with statements and "
        "proof outlines is [derivations.md](derivations.md) (written beside this report); the hand-written "
        "discussion of the slides' errors, with the extraction artefacts told apart, is `docs/errata.md` in the "
        "repository. Remake: `rigid derive` (table), `rigid report --only derivations --out DIR` (pages).",
        "",
        "| # | identity | slide topic | holds | numeric cross-check | erratum |",
        "|---|---|---|---|---|---|",
    ]
    for k, r in enumerate(results, 1):
        num = "—" if r.numeric_check is None else ("passed" if r.numeric_check else "**FAILED**")
        md.append(f"| {k} | `{r.name}` | {r.topic} | {'yes' if r.holds else '**NO**'} | {num} | "
                  f"{'yes' if r.erratum else ''} |")
    errata = [r for r in results if r.erratum]
    if errata:
        md += ["", "Errata found:", ""]
        md += [f"- **{r.name}**: {r.erratum}" for r in errata]
    data = derivations.to_json(results)
    return Section(KEY, "Derivations and errata", "\n".join(md), [], data,
                   files={"derivations.md": derivations.markdown(results, errata="../errata.md")})
