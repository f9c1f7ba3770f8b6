"""A module's forward for inference only: traced, frozen and rebuilt when its weights change.

The closed-loop policy runs small networks one step at a time, where PyTorch's per-call
Python (module hooks, autograd bookkeeping) costs as much as the arithmetic. On the CPU a
:class:`FrozenGraph` traces the module once (``torch.jit.trace``), freezes it
(``torch.jit.freeze``: weights and buffers become constants) and, if asked, optimises it
for inference (``torch.jit.optimize_for_inference``: oneDNN convolutions on pre-packed
weights). Freezing alone runs the same ATen operations in the same order, so its outputs
equal the eager module's bit for bit; the optimisation may round differently (it reorders
convolutions' arithmetic) and is only used where a test shows it does not.
"""

from __future__ import annotations

import warnings
from collections.abc import Hashable
from typing import Any

import torch
from torch import nn


class FrozenGraph:
    """``module(*inputs)`` under ``torch.inference_mode``, through a frozen graph on the CPU.

    The graph is traced on the first call and again whenever the module's weights or
    buffers change (in place, as ``load_state_dict`` or fitting a normaliser does, or by
    moving the module to another device or dtype) or the inputs' shapes or dtypes do (a
    trace keeps the branches its example took): it is keyed by each tensor's storage,
    dtype and version counter (a move to another device gives new storage). On other
    devices (CUDA), with ``frozen=False``, or with any of the module's submodules in
    training mode or holding forward hooks (which a frozen graph would not call, e.g. the
    saliency stage's capture of the BC network's inputs), it calls the module itself (the
    plain path).

    Args:
        module: The module to run; its ``forward`` must be traceable.
        optimize: Also ``torch.jit.optimize_for_inference`` the frozen graph.
        frozen: Use the frozen graph on the CPU (``False``: always the plain path).
    """

    def __init__(self, module: nn.Module, optimize: bool = False, frozen: bool = True) -> None:
        self.module, self.optimize, self.frozen = module, optimize, frozen
        self._graph: torch.jit.ScriptModule | None = None
        self._key: Hashable = None

    def __call__(self, *inputs: torch.Tensor) -> torch.Tensor:
        """The module's output for ``inputs``, as inference tensors (no autograd)."""
        with torch.inference_mode():
            key = self._state(inputs) if self.frozen else None
            if key is None:
                return self.module(*inputs)
            if key != self._key:
                with warnings.catch_warnings():
                    # torch 2.13 marks TorchScript deprecated; torch.compile takes tens of
                    # seconds to build and runs slower on these CPUs (docs/BENCHMARKS.md)
                    warnings.simplefilter("ignore", DeprecationWarning)
                    graph = torch.jit.freeze(torch.jit.trace(self.module, inputs))
                    if self.optimize:
                        graph = torch.jit.optimize_for_inference(graph)
                self._graph, self._key = graph, key
            return self._graph(*inputs)

    def _state(self, inputs: tuple[torch.Tensor, ...]) -> Hashable:
        """What a frozen graph for ``inputs`` depends on; ``None``: take the plain path.

        One walk over the module's submodules (their training flags, forward hooks, weights
        and buffers), since it runs at every call.
        """
        if any(x.device.type != "cpu" for x in inputs):
            return None
        key: list[Hashable] = [(x.dtype, x.shape) for x in inputs]
        for module in self.module.modules():
            if module.training or module._forward_pre_hooks or module._forward_hooks:
                return None
            for tensor in (*module._parameters.values(), *module._buffers.values()):
                if tensor is not None:
                    key.append((tensor.data_ptr(), tensor._version, tensor.dtype))
        return tuple(key)

    def __getstate__(self) -> dict[str, Any]:
        """Copies and pickles hold the module only: they build their own graph."""
        return {**self.__dict__, "_graph": None, "_key": None}

