"""How many worker processes an evaluation starts."""

from tactile_lfd.evaluation.runner import SECONDS_PER_WORKER, episode_workers
from tactile_lfd.workers import available_cores


def test_auto_workers_take_enough_simulated_seconds_each_and_a_given_count_is_kept(caplog):
    cores = available_cores()
    per = SECONDS_PER_WORKER
    assert episode_workers(None, 12, 12 * 15.0) == min(cores, 2)  # 12 default episodes
    assert episode_workers(None, 12, 12 * 2.0) == 1  # short ones: no pool
    assert episode_workers(None, 3, 3 * per) == min(cores, 3)
    assert episode_workers(None, 100, 100 * per) == cores
    assert episode_workers(None, 0, 0.0) == 1
    assert episode_workers(2, 12, 1.0) == 2 and episode_workers(4, 3, 1.0) == 3
    with caplog.at_level("WARNING"):
        assert episode_workers(2 * cores + 1, 100, 1.0) == 2 * cores + 1
        assert episode_workers(2 * cores + 1, 100, 1.0, "dagger.workers") == 2 * cores + 1
    assert f"eval.workers={2 * cores + 1} is more than twice the {cores} cores" in caplog.text
    assert f"dagger.workers={2 * cores + 1} is more than twice" in caplog.text
