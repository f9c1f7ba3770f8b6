"""``python -m tactile_lfd [overrides]``: the study's command line (:mod:`tactile_lfd.run`)."""

from tactile_lfd.run import main

if __name__ == "__main__":
    main()
