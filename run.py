"""Hydra entry point in the repository: compose ``conf/`` and run the selected stages.

The same command as ``python -m tactile_lfd`` and ``tactile-lfd`` (:mod:`tactile_lfd.run`,
whose ``pkg://tactile_lfd.conf`` is this ``conf/`` through the link ``tactile_lfd/conf``).

Examples: ``python run.py`` (every stage on the embedded default), ``python run.py
stage=preview`` (one stage), ``python run.py -m fusion=tile,flatten seed=0,1,2`` (a
multirun), ``python run.py -m experiment=comparison`` (the study),
``python run.py -m hparams_search=bc_optuna`` (a sweep).
"""

from tactile_lfd.run import main

if __name__ == "__main__":
    main()
