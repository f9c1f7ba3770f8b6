"""What the report's charts and tables state: the paper's 95 %, n per bar, the preview."""

from __future__ import annotations

from pathlib import Path

from tactile_lfd.data.atomic import write_json_atomic
from tactile_lfd.evaluation.metrics import wilson_interval
from tactile_lfd.report.figures import PAPER_LABEL, PAPER_RATE, success_rate_figure
from tactile_lfd.report.jobs import Job
from tactile_lfd.report.results_doc import by_variant, comparison_plot
from tactile_lfd.report.writer import write_report


def entry(successes: int, episodes: int) -> dict:
    return {"successes": successes, "episodes": episodes, "success_rate": successes / episodes,
            "ci95": list(wilson_interval(successes, episodes)), "agent": "policy"}


def job(overrides: list[str], **evaluation: dict) -> Job:
    return Job(" ".join(overrides), Path("/nowhere"), overrides, {"eval": evaluation})


def texts(figure) -> list[str]:
    return [text.get_text() for text in figure.axes[0].texts]


def assert_marks_the_paper(figure) -> None:
    [line] = [line for line in figure.axes[0].lines if line.get_linestyle() == "--"]
    assert list(line.get_ydata()) == [PAPER_RATE, PAPER_RATE]
    assert PAPER_LABEL == "paper (real rig): 95 %" and PAPER_LABEL in texts(figure)


def test_the_report_chart_marks_the_paper_and_states_n_per_bar():
    jobs = [job(["fusion=tile"], initial_pose=entry(12, 20), pushes=entry(3, 10)),
            job(["fusion=flatten"], initial_pose=entry(5, 20))]
    figure = success_rate_figure(jobs, ["initial_pose", "pushes"])
    assert_marks_the_paper(figure)
    assert sorted(t for t in texts(figure) if t.startswith("n=")) == ["n=10", "n=20", "n=20"]


def test_the_comparison_figure_states_the_pooled_n_per_bar():
    jobs = [job(["variant=proposed", f"seed={s}"], initial_pose=entry(15, 20),
                unseen_objects=entry(16, 20)) for s in range(3)]
    jobs.append(job(["variant=flatten", "seed=0"], initial_pose=entry(4, 20)))
    figure = comparison_plot(by_variant(jobs))
    assert_marks_the_paper(figure)
    assert sorted(t for t in texts(figure) if t.startswith("n=")) == ["n=20", "n=60", "n=60"]


def test_the_report_lists_each_previews_outcome_and_lift(tmp_path):
    for i, (outcome, lift) in enumerate((("success", 84.13), ("dropped", 12.0))):
        (tmp_path / str(i)).mkdir()
        write_json_atomic(tmp_path / str(i) / "results.json", {
            "stages": {"preview": {"seconds": 3.0, "cached": False}},
            "preview": {"outcome": outcome, "max_lift_mm": lift, "steps": 400 + i}})
    _, markdown = write_report(tmp_path)
    text = markdown.read_text()
    assert "Preview: the reference roll-and-lift" in text
    assert "| 0 | - | success | 84.1 | 400 |" in text and "| 1 | - | dropped | 12.0 | 401 |" in text
