"""The paper's seven teaming outcomes judged on one study: a table and plain sentences.

:func:`teaming.paper.judge` gives each outcome's verdict on the study's
:class:`teaming.paper.StudySummary`; here they become the report's table and
the per-seed columns of ``python -m analysis.seeds``, for the scenarios whose record
says the paper's outcomes apply (:func:`judged_on_the_paper`).
"""

from __future__ import annotations

import pandas as pd

from analysis.load import Results
from analysis.study_analysis import Analysis, study_summary
from teaming import paper, scenarios


def judged_on_the_paper(results: Results) -> bool:
    """Whether the paper's seven teaming outcomes apply: the ``paper_verdicts`` of the study's
    scenario record (``teaming.scenarios``); False for a scenario not registered here."""
    try:
        return scenarios.scenario(results.scenario).paper_verdicts
    except ValueError:
        return False


def verdict_table(analysis: Analysis) -> pd.DataFrame:
    """One row per outcome of :data:`teaming.paper.OUTCOMES`: id, the paper's claim and numbers, this study, verdict."""
    verdicts = paper.judge(study_summary(analysis))
    return pd.DataFrame(
        [
            {
                "#": outcome.id,
                "the paper": outcome.sentence,
                "paper's numbers": f"{outcome.paper} ({outcome.section})",
                "this study": verdict.reason,
                "verdict": verdict.verdict,
            }
            for outcome, verdict in zip(paper.OUTCOMES, verdicts)
        ]
    )


def verdict_sentences(verdicts: pd.DataFrame) -> list[str]:
    """Plain sentences: on which outcomes the simulation agrees, disagrees, or cannot be compared."""
    def ids(kind: str) -> list[str]:
        return [str(i) for i in verdicts.loc[verdicts["verdict"] == kind, "#"]]

    agree, disagree, untestable = ids("agrees"), ids("disagrees"), ids("not testable")
    total = len(verdicts)
    lines = [
        f"The simulation agrees with the paper on {len(agree)} of {total} outcomes"
        + (f" ({', '.join(agree)})" if agree else "")
        + "."
    ]
    for row in verdicts[verdicts["verdict"] == "disagrees"].itertuples():
        lines.append(f"It disagrees on outcome {row[1]} ({row[2].rstrip('.')}): {row[4]}.")
    if untestable:
        lines.append(f"Not testable with this data: outcome(s) {', '.join(untestable)}.")
    if not disagree and not untestable:
        lines.append("It disagrees on none.")
    return lines
