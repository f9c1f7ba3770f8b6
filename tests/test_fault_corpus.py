"""A corpus of corrupt files, generated here: each is refused naming it, or healed, losing nothing.

Every case writes real good files with the project's own writers (episodes, dataset
manifests, processed datasets, latent maps, stage artifacts, checkpoints, saved policies,
videos + CSV, ROS bags, a run's ``results.json`` and ``overrides.yaml``), damages one of
them (zero bytes, truncated, garbage, another schema, a NaN, another shape) and reads it
with the real reader the pipeline uses. The reader must either

- ``error``: raise an error whose message names the damaged file (or the key in it), or
- ``heal``: log a warning naming it and compute what it held again,

and every other file of the workspace must keep its bytes (hashed before and after; an
artifact moved aside as damaged is found, unchanged, in its ``<key>.damaged-<time>``
folder). ``test_the_corpus_counts`` gives the counts the README reports.
"""

from __future__ import annotations

import glob
import json
import logging
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest
import torch
from hydra.utils import instantiate

from tactile_lfd.data.artifacts import MARKER, cached_artifact
from tactile_lfd.data.dataset import MANIFEST, Dataset, file_sha256
from tactile_lfd.data.importers import import_recordings
from tactile_lfd.data.preprocess import preprocess_dataset
from tactile_lfd.data.processed import load_processed, read_info, save_processed
from tactile_lfd.data.schema import ImporterConfig, PreprocessConfig
from tactile_lfd.models.checkpoints import load_checkpoint
from tactile_lfd.models.factory import load_encoder, load_policy
from tactile_lfd.models.latents import cached_latents
from tactile_lfd.models.policy import Policy
from tactile_lfd.models.training import resume_checkpoint
from tactile_lfd.report.jobs import find_jobs
from tactile_lfd.testing.recordings import same_rate, write_bag, write_video_csv
from tactile_lfd.testing.synthetic import damage_frame, synthetic_episode, write_state_episode
from tactile_lfd.testing.toy_data import toy_episodes

SMALL = ("encoder=cae_small", "preprocess.image_size=32")
PREPROCESS = PreprocessConfig(image_size=32, chunk_frames=4, strict=True)


# ---- the workspace: good files of each kind, one of which is the target


@dataclass
class Workspace:
    """The good files of one case under ``root``; ``target`` is the one the case damages.

    Attributes:
        root: The case's folder.
        target: The file to damage (it also has a good sibling of its kind in ``root``).
        read: ``() -> result``: reads ``target`` as the pipeline does.
        context: What the builder made that a case's check needs.
    """

    root: Path
    target: Path
    read: Callable[[], Any]
    context: dict[str, Any]


def episodes_workspace(root: Path, tools: Tools) -> Workspace:
    """Two synthetic demos; the target ``demo_0001.h5``, read by preprocessing (strict)."""
    dataset = Dataset(root / "src", create=True)
    for i in range(2):
        dataset.add(synthetic_episode(f"demo_{i:04d}", seconds=0.2, frame_shape=(48, 64), seed=i))
    target = dataset.path("demo_0001")

    def read() -> Any:
        return preprocess_dataset(dataset.root, PREPROCESS, root / "cache")

    return Workspace(root, target, read, {"dataset": dataset})


def state_episodes_workspace(root: Path, tools: Tools) -> Workspace:
    """As :func:`episodes_workspace`, the frames stored as taxel states (``data.frames=state``)."""
    dataset = Dataset(root / "src", create=True)
    for i in range(2):
        dataset.register(write_state_episode(dataset.path(f"demo_{i:04d}"), f"demo_{i:04d}",
                                             seed=i))
    target = dataset.path("demo_0001")

    def read() -> Any:
        return preprocess_dataset(dataset.root, PREPROCESS, root / "cache")

    return Workspace(root, target, read, {"dataset": dataset})


def manifest_workspace(root: Path, tools: Tools) -> Workspace:
    """As :func:`episodes_workspace`, the target the folder's ``manifest.json``."""
    space = episodes_workspace(root, tools)
    space.target = space.context["dataset"].root / MANIFEST
    return space


def processed_cache_workspace(root: Path, tools: Tools) -> Workspace:
    """Two synthetic demos preprocessed; the target the cached file, which preprocessing reuses."""
    space = episodes_workspace(root, tools)
    source = space.context["dataset"].root
    target, _ = preprocess_dataset(source, PREPROCESS, root / "cache")

    def read() -> Any:
        path, cached = preprocess_dataset(source, PREPROCESS, root / "cache")
        assert path == target and not cached
        return load_processed(path)

    return Workspace(root, target, read, {})


def processed_workspace(root: Path, tools: Tools) -> Workspace:
    """Two processed datasets; the target one holding two toy demos, read whole."""
    episodes = toy_episodes(demos=2, cae_trials=1, frames=6, size=32)
    save_processed(root / "processed-other.h5", episodes[2:], {"key": "other"})
    target = save_processed(root / "processed-target.h5", episodes[:2], {"key": "target"})

    def read() -> Any:
        read_info(target)
        return load_processed(target)

    return Workspace(root, target, read, {})


def latents_workspace(root: Path, tools: Tools) -> Workspace:
    """Latent maps of two toy demos cached by a small real encoder (and another dataset's)."""
    torch.manual_seed(0)
    encoder = instantiate(tools.cfg.encoder.net)
    episodes = toy_episodes(demos=3, cae_trials=0, frames=4, size=32)
    cached_latents(encoder, episodes[2:], root / "latents")
    first, _ = cached_latents(encoder, episodes[:2], root / "latents")
    [target] = (p for p in (root / "latents").glob("*.npz")
                if episodes[0].name in p.read_bytes().decode("latin-1"))

    def read() -> Any:
        latents, cached = cached_latents(encoder, episodes[:2], root / "latents")
        assert not cached
        for got, want in zip(latents, first, strict=True):
            np.testing.assert_array_equal(got, want)
        return latents

    return Workspace(root, target, read, {"episodes": episodes[:2]})


def artifact_workspace(root: Path, tools: Tools) -> Workspace:
    """Two ``train_cae`` artifacts of real stage checkpoints; the target's ``artifact.json``."""
    def compute(folder: Path) -> dict[str, Any]:
        return {"checkpoint": tools.save(folder / "cae" / "checkpoints")["cae"]["checkpoint"]}

    files = {"checkpoint": load_checkpoint}
    cached_artifact(root / "cache", "train_cae", {"other": 1}, compute, files)
    artifact = cached_artifact(root / "cache", "train_cae", {"a": 1}, compute, files)

    def read() -> Any:
        again = cached_artifact(root / "cache", "train_cae", {"a": 1}, compute, files)
        assert not again.cached and (again.path / MARKER).is_file()
        assert "state_dict" in load_checkpoint(again.results["checkpoint"])
        return again

    return Workspace(root, artifact.path / MARKER, read, {"artifact": artifact})


def artifact_checkpoint_workspace(root: Path, tools: Tools) -> Workspace:
    """As :func:`artifact_workspace`, the target the checkpoint its record names."""
    space = artifact_workspace(root, tools)
    folder = space.context["artifact"].path
    space.target = folder / json.loads((folder / MARKER).read_text())["results"]["checkpoint"]
    return space


def best_checkpoint_workspace(root: Path, tools: Tools) -> Workspace:
    """A policy's two stage checkpoints; the target the CAE's, read by ``load_encoder``."""
    good = tools.save(root / "run")
    target = Path(good["cae"]["checkpoint"])
    return Workspace(root, target, lambda: load_encoder(tools.cfg, target), {"good": good})


def bc_checkpoint_workspace(root: Path, tools: Tools) -> Workspace:
    """As :func:`best_checkpoint_workspace`, the target the BC's, read by ``load_policy``."""
    good = tools.save(root / "run")
    target = Path(good["bc"]["checkpoint"])

    def read() -> Any:
        return load_policy(tools.cfg, load_encoder(tools.cfg, good["cae"]["checkpoint"]), target)

    return Workspace(root, target, read, {"good": good})


def last_checkpoint_workspace(root: Path, tools: Tools) -> Workspace:
    """An interrupted stage's ``cae/checkpoints/last.ckpt``, which resuming reads."""
    good = tools.save(root / "run" / "cae" / "checkpoints")
    target = Path(good["cae"]["checkpoint"]).rename(root / "run/cae/checkpoints/last.ckpt")

    def read() -> Any:
        assert resume_checkpoint(True, "cae", root / "run" / "cae") is None  # starts afresh
        assert not target.exists()  # moved aside, so that the next try does not trip on it

    return Workspace(root, target, read, {})


def policy_workspace(root: Path, tools: Tools) -> Workspace:
    """A saved policy (``bc/policy.pt``) beside its stage checkpoints."""
    tools.save(root / "bc")
    target = tools.policy.save(root / "bc" / "policy.pt")
    return Workspace(root, target, lambda: Policy.from_checkpoint(target), {})


def video_csv_workspace(root: Path, tools: Tools, part: str = "poses.csv") -> Workspace:
    """A recording (two FFV1 videos, poses.csv, frames.csv), imported beside a good episode."""
    episode = same_rate(synthetic_episode("demo_0000", seconds=0.1, frame_shape=(48, 64)))
    folder = write_video_csv(root / "rec", episode, "FFV1", ".avi", frames_csv=True)
    Dataset(root / "dst", create=True).add(episode)  # imported earlier: must stay as it is
    cfg = ImporterConfig(compression="lzf", fps=60.0)
    return Workspace(root, folder / part,
                     lambda: import_recordings("video_csv", folder, root / "dst", cfg), {})


def bag_workspace(root: Path, tools: Tools, ros1: bool = True) -> Workspace:
    """A ROS 1 ``.bag`` (or a ROS 2 bag folder's database), imported beside a good episode."""
    episode = synthetic_episode("demo_0000", seconds=0.05, frame_shape=(24, 32))
    bag = write_bag(root / ("rec.bag" if ros1 else "rec"), episode, ros1, "rgb8")
    Dataset(root / "dst", create=True).add(episode)
    target = bag if ros1 else next(p for p in bag.iterdir() if p.name != "metadata.yaml")
    cfg = ImporterConfig(compression="lzf")
    return Workspace(root, target, lambda: import_recordings("rosbag", bag, root / "dst", cfg),
                     {"bag": bag})


def run_dir_workspace(root: Path, tools: Tools, part: str = "results.json") -> Workspace:
    """A sweep of two finished jobs; the report reads their results and overrides."""
    for job in ("0", "1"):
        (root / "sweep" / job / ".hydra").mkdir(parents=True)
        (root / "sweep" / job / "results.json").write_text(json.dumps({"stages": {}}))
        (root / "sweep" / job / ".hydra" / "overrides.yaml").write_text(f"- seed={job}\n")
    return Workspace(root, root / "sweep" / "1" / part, lambda: find_jobs(root / "sweep"), {})


# ---- damage


def zero_bytes(path: Path) -> None:
    path.write_bytes(b"")


def truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def garbage(path: Path) -> None:
    path.write_bytes(np.random.default_rng(0).bytes(4096))


def h5_edit(edit: Callable[[h5py.File], None]) -> Callable[[Path], None]:
    """Damage: ``edit`` applied to the HDF5 file in place (past the writers' checks)."""
    def damage(path: Path) -> None:
        with h5py.File(path, "r+") as f:
            edit(f)
    return damage


def h5_replace(name: str, value: Callable[[np.ndarray], np.ndarray]) -> Callable[[Path], None]:
    """Damage: dataset ``name`` replaced by ``value(old)`` (another shape or content)."""
    def edit(f: h5py.File) -> None:
        old = f[name][()]
        del f[name]
        f[name] = value(old)
    return h5_edit(edit)


def h5_set(name: str, index: Any, value: float) -> Callable[[Path], None]:
    def edit(f: h5py.File) -> None:
        f[name][index] = value
    return h5_edit(edit)


def h5_attr(name: str, value: Any, at: str = "/") -> Callable[[Path], None]:
    """Damage: attribute ``name`` of the group ``at`` set to ``value`` (``None``: deleted)."""
    def edit(f: h5py.File) -> None:
        if value is None:
            del f[at].attrs[name]
        else:
            f[at].attrs[name] = value
    return h5_edit(edit)


def another_sensor(path: Path) -> None:
    """Damage: the left TacTip's sensor config with another noise seed (another renderer)."""
    with h5py.File(path, "r+") as f:
        group = f["streams/tactile_left"]
        group.attrs["sensor"] = json.dumps({**json.loads(group.attrs["sensor"]), "seed": 3})


def h5_delete(name: str) -> Callable[[Path], None]:
    def edit(f: h5py.File) -> None:
        del f[name]
    return h5_edit(edit)


def empty_hdf5(path: Path) -> None:
    """Another schema: a valid HDF5 file holding nothing."""
    path.unlink()
    h5py.File(path, "w").close()


def json_edit(edit: Callable[[Any], Any]) -> Callable[[Path], None]:
    """Damage: the JSON file rewritten as ``edit(contents)`` (valid JSON, wrong schema)."""
    def damage(path: Path) -> None:
        path.write_text(json.dumps(edit(json.loads(path.read_text()))))
    return damage


def with_results(**entries: Any) -> Callable[[Path], None]:
    return json_edit(lambda record: {**record, "results": {**record["results"], **entries}})


def npz_write(change: Callable[[dict[str, np.ndarray]], dict[str, np.ndarray]]
              ) -> Callable[[Path], None]:
    """Damage: the latents file rewritten with ``change(arrays)``."""
    def damage(path: Path) -> None:
        with np.load(path) as stored:
            arrays = {name: stored[name] for name in stored.files}
        with open(path, "wb") as f:
            np.savez(f, **change(arrays))
    return damage


def first_entry(change: Callable[[np.ndarray], Any]) -> Callable[[Path], None]:
    def edit(arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        name = sorted(arrays)[0]
        return {**arrays, name: change(arrays[name])}
    return npz_write(edit)


def with_nan(array: np.ndarray) -> np.ndarray:
    array = array.copy()
    array.flat[7] = np.nan
    return array


def torch_write(contents: Callable[[dict[str, Any]], Any]) -> Callable[[Path], None]:
    """Damage: the checkpoint rewritten by ``torch.save`` as ``contents(old)``."""
    def damage(path: Path) -> None:
        torch.save(contents(load_checkpoint(path)), path)
    return damage


def with_state(change: Callable[[dict[str, torch.Tensor]], dict[str, torch.Tensor]]
               ) -> Callable[[Path], None]:
    return torch_write(lambda old: {**old, "state_dict": change(old["state_dict"])})


def first_weight(change: Callable[[torch.Tensor], torch.Tensor]) -> Callable[[Path], None]:
    def edit(state: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        key = next(k for k in state if k.startswith("net.") and k.endswith("weight"))
        return {**state, key: change(state[key])}
    return with_state(edit)


def nan_weight(tensor: torch.Tensor) -> torch.Tensor:
    tensor = tensor.clone()
    tensor.view(-1)[3] = torch.nan
    return tensor


def text(content: str) -> Callable[[Path], None]:
    def damage(path: Path) -> None:
        path.write_text(content)
    return damage


def edit_line(index: int, edit: Callable[[str], str]) -> Callable[[Path], None]:
    """Damage: line ``index`` of a text file replaced by ``edit(line)``."""
    def damage(path: Path) -> None:
        lines = path.read_text().splitlines()
        lines[index] = edit(lines[index])
        path.write_text("\n".join(lines) + "\n")
    return damage


def cell(column: int, value: str) -> Callable[[str], str]:
    def edit(line: str) -> str:
        cells = line.split(",")
        cells[column] = value
        return ",".join(cells)
    return edit


# ---- the corpus


@dataclass(frozen=True)
class Case:
    """One corrupt file: what is damaged, how, and what the reader must do.

    Attributes:
        workspace: Builds the good files and names the target.
        damage: Damages the target in place.
        outcome: ``error`` (raised, naming it) or ``heal`` (a warning naming it, then
            recomputed).
        says: A regular expression the message must also match (the problem in words).
    """

    workspace: Callable[[Path, Tools], Workspace]
    damage: Callable[[Path], None]
    outcome: str
    says: str = ""


def poses_csv(root: Path, tools: Tools) -> Workspace:
    return video_csv_workspace(root, tools, "poses.csv")


def frames_csv(root: Path, tools: Tools) -> Workspace:
    return video_csv_workspace(root, tools, "frames.csv")


def left_video(root: Path, tools: Tools) -> Workspace:
    return video_csv_workspace(root, tools, "tactile_left.avi")


def ros2_bag(root: Path, tools: Tools) -> Workspace:
    return bag_workspace(root, tools, ros1=False)


def ros2_metadata(root: Path, tools: Tools) -> Workspace:
    space = bag_workspace(root, tools, ros1=False)
    space.target = space.context["bag"] / "metadata.yaml"
    return space


def overrides_yaml(root: Path, tools: Tools) -> Workspace:
    return run_dir_workspace(root, tools, ".hydra/overrides.yaml")


PROPRIO = "streams/proprio/value"
LEFT = "streams/tactile_left"
CORPUS: dict[str, Case] = {
    # episode files (preprocessing, strict, and the episode reader)
    "episode: zero bytes": Case(episodes_workspace, zero_bytes, "error", "cannot be opened"),
    "episode: truncated": Case(episodes_workspace, truncate, "error", "cannot be opened"),
    "episode: garbage": Case(episodes_workspace, garbage, "error", "cannot be opened"),
    "episode: empty HDF5": Case(episodes_workspace, empty_hdf5, "error", "format"),
    "episode: another format": Case(episodes_workspace, h5_attr("format", "robomimic"),
                                    "error", "robomimic"),
    "episode: newer format version": Case(episodes_workspace, h5_attr("format_version", 99),
                                          "error", "newer"),
    "episode: metadata not JSON": Case(episodes_workspace, h5_attr("extra", "{not json"),
                                       "error", ""),
    "episode: no proprio stream": Case(episodes_workspace, h5_delete("streams/proprio"),
                                       "error", "missing streams"),
    "episode: stream without times": Case(episodes_workspace, h5_delete("streams/command/time"),
                                          "error", "'command': no 'time'"),
    "episode: fewer values than times": Case(
        episodes_workspace, h5_replace(PROPRIO, lambda v: v[:-5]), "error",
        "timestamps but"),
    "episode: poses of 11 numbers": Case(
        episodes_workspace, h5_replace(PROPRIO, lambda v: v[:, :11]), "error", "proprio"),
    "episode: frames of another dtype": Case(
        episodes_workspace, h5_replace("streams/tactile_left/frames", lambda v: v * 1.0),
        "error", "tactile_left"),
    "episode: times going back": Case(
        episodes_workspace, h5_replace("streams/proprio/time", lambda t: t[::-1].copy()),
        "error", "not strictly increasing"),
    "episode: NaN pose": Case(episodes_workspace, h5_set(PROPRIO, (5, 2), np.nan), "error",
                              r"non-finite value nan at index \(5, 2\)"),
    "episode: infinite command": Case(
        episodes_workspace, h5_set("streams/command/value", (9, 0), -np.inf), "error",
        r"non-finite value -inf at index \(9, 0\)"),
    "episode: damaged frame bytes": Case(
        episodes_workspace, lambda p: damage_frame(p, "tactile_left", 3), "error",
        "unreadable data"),
    # episode files whose frames are stored as taxel states (re-rendered when read)
    "state episode: damaged state bytes": Case(
        state_episodes_workspace, lambda p: damage_frame(p, "tactile_left", 0, "state"),
        "error", "'tactile_left': unreadable data"),
    "state episode: no frame digests": Case(
        state_episodes_workspace, h5_delete(f"{LEFT}/digest"), "error",
        "'tactile_left': no 'digest' dataset"),
    "state episode: a wrong frame digest": Case(
        state_episodes_workspace, h5_set(f"{LEFT}/digest", 4, 0), "error",
        "'tactile_left': frame 4 rendered from its stored taxel state differs"),
    "state episode: no sensor config": Case(
        state_episodes_workspace, h5_attr("sensor", None, at=LEFT), "error",
        "without the 'sensor' attribute"),
    "state episode: sensor config not JSON": Case(
        state_episodes_workspace, h5_attr("sensor", "{width: 64", at=LEFT), "error",
        "sensor config cannot be read"),
    "state episode: another sensor config": Case(
        state_episodes_workspace, another_sensor, "error",
        "frame 0 rendered from its stored taxel state differs.*renderer or config changed"),
    "state episode: NaN state": Case(
        state_episodes_workspace, h5_set(f"{LEFT}/state", (3, 7), np.nan), "error",
        r"non-finite value nan at index \(3, 7\)"),
    "state episode: fewer states than times": Case(
        state_episodes_workspace, h5_replace(f"{LEFT}/state", lambda v: v[:-2]), "error",
        r"'state' has shape \(10, 332\), expected \(12, 332\)"),
    "state episode: unknown storage": Case(
        state_episodes_workspace, h5_attr("storage", "video", at=LEFT), "error",
        "unknown storage 'video'"),
    # the dataset's manifest
    "manifest: garbage": Case(manifest_workspace, garbage, "error", "not a valid manifest"),
    "manifest: another format": Case(manifest_workspace, json_edit(lambda m: {**m, "format": 1}),
                                     "error", "not a valid manifest"),
    "manifest: entry of another schema": Case(
        manifest_workspace, json_edit(lambda m: {**m, "episodes": {"demo_0000": {"f": 1}}}),
        "error", "not a valid manifest"),
    # processed datasets: the preprocess cache, logged and written again
    "processed cache: truncated": Case(processed_cache_workspace, truncate, "heal",
                                       "recomputing the processed dataset"),
    "processed cache: garbage": Case(processed_cache_workspace, garbage, "heal",
                                     "cannot be opened"),
    "processed cache: another key": Case(processed_cache_workspace,
                                         h5_attr("info", json.dumps({"key": "x"})), "heal",
                                         "holds key x"),
    # processed datasets, read whole
    "processed: zero bytes": Case(processed_workspace, zero_bytes, "error", "cannot be opened"),
    "processed: truncated": Case(processed_workspace, truncate, "error", "cannot be opened"),
    "processed: an episode file instead": Case(
        processed_workspace, h5_attr("format", "tactile_lfd.episode"), "error",
        "not a processed dataset"),
    "processed: info not JSON": Case(processed_workspace, h5_attr("info", "{"), "error", "info"),
    "processed: no ssim array": Case(processed_workspace, h5_delete("episodes/demo_1/ssim"),
                                     "error", "ssim"),
    "processed: rows differ": Case(
        processed_workspace, h5_replace("episodes/demo_1/proprio", lambda v: v[:-1]),
        "error", "proprio has 5 rows"),
    "processed: NaN action": Case(
        processed_workspace, h5_set("episodes/demo_0/action", (2, 3), np.nan), "error",
        r"action: non-finite value nan at index \(2, 3\)"),
    # cached latent maps: logged and computed again
    "latents: zero bytes": Case(latents_workspace, zero_bytes, "heal", "recomputing"),
    "latents: truncated": Case(latents_workspace, truncate, "heal", "recomputing"),
    "latents: garbage": Case(latents_workspace, garbage, "heal", "recomputing"),
    "latents: an episode missing": Case(
        latents_workspace, npz_write(lambda a: dict(list(a.items())[1:])), "heal",
        r"lacks the latents of episodes \['demo_0'\]"),
    "latents: another shape": Case(latents_workspace, first_entry(lambda a: a[:-1]), "heal",
                                   "shape"),
    "latents: NaN": Case(latents_workspace, first_entry(with_nan), "heal", "non-finite"),
    "latents: object array": Case(
        latents_workspace, first_entry(lambda a: np.array([None, 1], dtype=object)), "heal",
        "recomputing"),
    # a stage artifact's record: moved aside, computed again
    "artifact.json: zero bytes": Case(artifact_workspace, zero_bytes, "heal", "cannot be read"),
    "artifact.json: garbage": Case(artifact_workspace, garbage, "heal", "cannot be read"),
    "artifact.json: a list": Case(artifact_workspace, text("[]"), "heal", "cannot be read"),
    "artifact.json: results a number": Case(artifact_workspace,
                                            json_edit(lambda r: {**r, "results": 3}), "heal",
                                            "cannot be read"),
    "artifact.json: hashes a list": Case(artifact_workspace,
                                         json_edit(lambda r: {**r, "files": []}), "heal",
                                         "cannot be read"),
    "artifact.json: checkpoint not a path": Case(artifact_workspace, with_results(checkpoint=5),
                                                 "heal", "cannot be read"),
    "artifact checkpoint: zero bytes": Case(artifact_checkpoint_workspace, zero_bytes, "heal",
                                            "has SHA-256"),
    "artifact checkpoint: garbage": Case(artifact_checkpoint_workspace, garbage, "heal",
                                         "has SHA-256"),
    # the best checkpoints a policy is built from
    "best CAE checkpoint: zero bytes": Case(best_checkpoint_workspace, zero_bytes, "error",
                                            "cannot be read"),
    "best CAE checkpoint: garbage": Case(best_checkpoint_workspace, garbage, "error",
                                         "cannot be read"),
    "best CAE checkpoint: a list": Case(best_checkpoint_workspace, torch_write(lambda c: [1, 2]),
                                        "error", "not a dict"),
    "best CAE checkpoint: no state_dict": Case(
        best_checkpoint_workspace, torch_write(lambda c: {"stage": "cae"}), "error",
        "no state_dict"),
    "best CAE checkpoint: weights of another shape": Case(
        best_checkpoint_workspace, first_weight(lambda w: w[:1]), "error", "size mismatch"),
    "best CAE checkpoint: NaN weight": Case(best_checkpoint_workspace, first_weight(nan_weight),
                                            "error", "non-finite value nan"),
    "best BC checkpoint: truncated": Case(bc_checkpoint_workspace, truncate, "error",
                                          "cannot be read"),
    "best BC checkpoint: a missing weight": Case(
        bc_checkpoint_workspace,
        with_state(lambda s: dict(list(s.items())[1:])), "error", "Missing key"),
    "best BC checkpoint: infinite weight": Case(
        bc_checkpoint_workspace, first_weight(lambda w: w + torch.inf), "error",
        "non-finite value inf"),
    # the last checkpoint an interrupted stage resumes from: set aside, training starts afresh
    "last checkpoint: zero bytes": Case(last_checkpoint_workspace, zero_bytes, "heal",
                                        "cannot be read"),
    "last checkpoint: truncated": Case(last_checkpoint_workspace, truncate, "heal",
                                       "cannot be read"),
    "last checkpoint: a tensor": Case(last_checkpoint_workspace,
                                      torch_write(lambda c: torch.zeros(3)), "heal",
                                      "not a dict"),
    # the saved policy
    "policy.pt: truncated": Case(policy_workspace, truncate, "error", "cannot be read"),
    "policy.pt: no format": Case(policy_workspace, torch_write(lambda c: {**c, "format": "x"}),
                                 "error", "not a saved policy"),
    "policy.pt: weights of another shape": Case(
        policy_workspace, torch_write(lambda c: {**c, "state_dict": {
            k: v[:1] if k.endswith("weight") else v for k, v in c["state_dict"].items()}}),
        "error", "size mismatch"),
    # the video + CSV importer
    "poses.csv: zero bytes": Case(poses_csv, zero_bytes, "error", "no header row"),
    "poses.csv: garbage": Case(poses_csv, garbage, "error", ""),
    "poses.csv: a short row": Case(poses_csv, edit_line(-1, lambda line: line[: len(line) // 2]),
                                   "error", "not a numeric CSV"),
    "poses.csv: a word in a cell": Case(poses_csv, edit_line(3, cell(4, "oops")), "error",
                                        "not a numeric CSV"),
    "poses.csv: infinite cell": Case(poses_csv, edit_line(2, cell(5, "inf")), "error",
                                     r"non-finite value inf in data row 1 \(line 3\)"),
    "frames.csv: NaN time": Case(frames_csv, edit_line(2, cell(1, "nan")), "error",
                                 "column 'time_right': non-finite"),
    "video: zero bytes": Case(left_video, zero_bytes, "error", "cannot open"),
    "video: garbage": Case(left_video, garbage, "error", "cannot open"),
    "video: truncated": Case(left_video, truncate, "error", "frames"),
    # ROS bags
    "ROS 1 bag: zero bytes": Case(bag_workspace, zero_bytes, "error", ""),
    "ROS 1 bag: truncated": Case(bag_workspace, truncate, "error", ""),
    "ROS 1 bag: garbage": Case(bag_workspace, garbage, "error", ""),
    "ROS 2 bag: database truncated": Case(ros2_bag, truncate, "error", ""),
    "ROS 2 bag: metadata.yaml garbage": Case(ros2_metadata, text("rosbag2_bagfile_information:"
                                                                 " [unclosed\n"), "error", ""),
    # a run's results and overrides (the report reads them)
    "results.json: truncated": Case(run_dir_workspace, truncate, "error", "results.json"),
    "results.json: a list": Case(run_dir_workspace, text("[1, 2]"), "error", "not a mapping"),
    "overrides.yaml: not YAML": Case(overrides_yaml, text("- seed=1\n  - : [\n"), "error", ""),
    "overrides.yaml: a mapping": Case(overrides_yaml, text("seed: 1\n"), "error",
                                      "not a list"),
}


# ---- the checks


class Tools:
    """What several workspaces build from: the small composed config and a real policy."""

    def __init__(self, cfg, save_stage_checkpoints) -> None:
        self.cfg = cfg
        self.policy = Policy.from_config(cfg)
        self._save = save_stage_checkpoints
        self._optimizer = instantiate(cfg.encoder.optimizer)

    def save(self, folder: Path) -> dict[str, dict[str, str]]:
        """The policy's CAE and BC stage checkpoints in ``folder``, as ``run_stages`` holds them."""
        folder.mkdir(parents=True, exist_ok=True)
        return self._save(self.policy, folder, self._optimizer)


@pytest.fixture
def tools(compose_cfg, save_stage_checkpoints) -> Tools:
    return Tools(compose_cfg(*SMALL), save_stage_checkpoints)


def file_hashes(root: Path) -> dict[Path, str]:
    """SHA-256 of every file under ``root`` but the locks (which record their holder)."""
    return {p: file_sha256(p) for p in root.rglob("*") if p.is_file() and p.suffix != ".lock"}


def kept(path: Path, sha256: str, after: dict[Path, str]) -> bool:
    """Whether ``path`` still holds ``sha256``, in place or in a folder set aside as damaged."""
    if after.get(path) == sha256:
        return True
    parts = path.parts
    for i in range(1, len(parts) - 1):
        for moved in Path(*parts[:i]).glob(f"{glob.escape(parts[i])}.damaged-*"):
            if after.get(moved.joinpath(*parts[i + 1:])) == sha256:
                return True
    return False


def test_the_corpus_counts():
    """At least 25 distinct damaged files, of every kind of file the project reads."""
    outcomes = [case.outcome for case in CORPUS.values()]
    assert len(CORPUS) >= 25 and set(outcomes) == {"error", "heal"}
    assert len({c.workspace for c in CORPUS.values()}) >= 15


@pytest.mark.parametrize("name", CORPUS)
def test_a_corrupt_file_is_named_and_no_good_file_is_lost(name, tmp_path, tools, caplog):
    case = CORPUS[name]
    space = case.workspace(tmp_path, tools)
    good = {p: h for p, h in file_hashes(tmp_path).items() if p != space.target}
    assert space.target.is_file()
    case.damage(space.target)
    with caplog.at_level(logging.WARNING):
        if case.outcome == "error":
            with pytest.raises(Exception) as error:  # noqa: PT011 - the message is checked
                space.read()
            message = str(error.value)
            assert isinstance(error.value, ValueError | OSError), repr(error.value)
        else:
            space.read()
            message = "\n".join(r.getMessage() for r in caplog.records
                                if r.levelno >= logging.WARNING)
    assert str(space.target) in message, message
    assert re.search(case.says, message), message
    after = file_hashes(tmp_path)
    lost = [str(p.relative_to(tmp_path)) for p, h in good.items() if not kept(p, h, after)]
    assert not lost, f"good files lost or changed: {lost}"
