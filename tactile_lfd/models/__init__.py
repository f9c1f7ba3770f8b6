"""Tactile encoder (CAE), fusions, policy heads, their Lightning modules and training stages.

Entry points (import them from their modules; this package imports nothing heavy, so that
the config schema can be loaded without torch):

- :mod:`tactile_lfd.models.training`: ``train_cae(cfg, episodes, run_dir)``,
  ``train_bc(cfg, episodes, encoder, run_dir)`` (Lightning's fitting).
- :mod:`tactile_lfd.models.factory`: the policy built and loaded for inference from a
  composed config: ``load_encoder(cfg, ckpt)``, ``load_policy(cfg, encoder, ckpt)``,
  ``build_policy(cfg, weights)``, the picklable ``PolicyWeights``.
- :mod:`tactile_lfd.models.bc_net`: ``build_bc_net(cfg, latent_shape)``.
- :mod:`tactile_lfd.models.checkpoints`: ``load_checkpoint(path)``, the one way a checkpoint
  is read (never running code from it; ``CheckpointError`` names a refused or damaged file).
- :mod:`tactile_lfd.models.latents`: ``encode_episodes(encoder, episodes)``,
  ``cached_latents(encoder, episodes, cache_dir)``.
- :mod:`tactile_lfd.models.policy`: ``Policy.act(tactile_left, tactile_right, ssim, proprio)``
  (``Policy.act_batch(images, ssim, proprio, memories)``: several episodes' steps at once);
  ``Policy.from_config(cfg)``, ``policy.save(path)`` and ``Policy.from_checkpoint(path)``
  (weights, normalisers and the config sections that build it: no composed config needed);
  ``ConvAutoencoder.from_checkpoint(path)`` (:mod:`tactile_lfd.models.cae`) likewise for a
  ``train_cae`` checkpoint.
- :mod:`tactile_lfd.models.schema`: the config schemas of the model and training groups.
"""
