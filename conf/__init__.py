"""The configs as a package, so that Hydra finds them as ``pkg://tactile_lfd.conf``.

The package ``tactile_lfd`` links this folder as ``tactile_lfd/conf`` (README, "Packaged
command line"); only its YAML files are configs.
"""
