"""How many worker processes an evaluation starts."""

from tactile_lfd.evaluation.runner import episode_workers
from tactile_lfd.workers import available_cores


def test_auto_workers_take_at_least_eight_episodes_each_and_a_given_count_is_kept(caplog):
    cores = available_cores()
    assert episode_workers(None, 12) == min(cores, 2) and episode_workers(None, 3) == 1
    assert episode_workers(None, 8 * cores + 1) == cores
    assert episode_workers(2, 12) == 2 and episode_workers(4, 3) == 3
    with caplog.at_level("WARNING"):
        assert episode_workers(2 * cores + 1, 100) == 2 * cores + 1
        assert episode_workers(2 * cores + 1, 100, "dagger.workers") == 2 * cores + 1
    assert f"eval.workers={2 * cores + 1} is more than twice the {cores} cores" in caplog.text
    assert f"dagger.workers={2 * cores + 1} is more than twice" in caplog.text
