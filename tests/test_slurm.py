"""A real SLURM cluster on this host: a multirun through ``hydra/launcher=submitit_slurm``.

The module's fixture configures and starts a single-node cluster (Debian's ``slurm-wlm`` and
``munge``; ``.ci/run`` installs them) in a temporary folder: its own munge key and socket, a
``slurm.conf`` with one node (this host, its CPUs) in one partition ``debug``, the controller
and node daemons on free ports. It leaves nothing behind: the jobs are cancelled, the daemons
stopped and the folder removed at the end. The test skips only when the binaries are absent.
"""

from __future__ import annotations

import getpass
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

pytestmark = pytest.mark.e2e  # SLURM daemons, and run.py's jobs submitted to them

ROOT = Path(__file__).resolve().parents[1]
DAEMONS = ("munged", "slurmctld", "slurmd")
CLIENTS = ("sbatch", "srun", "sinfo", "squeue", "scontrol", "scancel")
START_TIMEOUT_S = 60.0
# The tiny cluster's job size: the launcher's defaults (1 GPU, 8 cores, 32 GB, 3 h) fit no node
# here. The node declares 2 GB (RealMemory); memory is not a consumable (CR_Core), so the two
# jobs run side by side on a core each.
LAUNCHER = ["hydra/launcher=submitit_slurm", "hydra.launcher.partition=debug",
            "hydra.launcher.timeout_min=10", "hydra.launcher.cpus_per_task=1",
            "hydra.launcher.gpus_per_node=null", "hydra.launcher.mem_gb=1"]


def _which(name: str) -> str | None:
    """The path of a SLURM or munge binary (daemons live in ``/usr/sbin``, off some PATHs)."""
    path = os.pathsep.join([os.environ.get("PATH", ""), "/usr/sbin", "/sbin"])
    return shutil.which(name, path=path)


def _free_port() -> int:
    """A TCP port no process listens on now (the daemons bind it a moment later)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@dataclass
class Cluster:
    """A running single-node SLURM cluster.

    Attributes:
        folder: Its configuration, munge key and socket, state, spool and logs.
        node: The name of its one node (this host's short name).
        env: The environment of a client of this cluster (``SLURM_CONF`` set, no inherited
            ``SLURM_*`` job variables).
        bins: The path of every daemon and client binary.
        daemons: The daemon processes, in start order.
    """

    folder: Path
    node: str
    env: dict[str, str]
    bins: dict[str, str]
    daemons: list[subprocess.Popen] = field(default_factory=list)

    def run(self, name: str, *args: str) -> str:
        """Run the client ``name`` with ``args`` against this cluster; its stdout."""
        done = subprocess.run([self.bins[name], *args], env=self.env, capture_output=True,
                              text=True, timeout=30)
        if done.returncode:
            raise RuntimeError(f"{name} {' '.join(args)} failed: {done.stderr.strip()}\n"
                               f"{self.logs()}")
        return done.stdout

    def logs(self, chars: int = 2000) -> str:
        """The end of every daemon's log, for a failure's message."""
        parts = []
        for log in sorted((self.folder / "log").glob("*.log")):
            parts.append(f"--- {log.name}\n{log.read_text(errors='replace')[-chars:]}")
        return "\n".join(parts)


def _slurm_conf(folder: Path, node: str, user: str) -> str:
    """A minimal ``slurm.conf``: one node (this host) in one partition, no cgroups, no database."""
    return "\n".join([
        "ClusterName=tactile",
        f"SlurmctldHost={node}(127.0.0.1)",
        f"SlurmctldPort={_free_port()}",
        f"SlurmdPort={_free_port()}",
        f"SlurmUser={user}",
        f"SlurmdUser={user}",
        "AuthType=auth/munge",
        "CredType=cred/munge",
        f"AuthInfo=socket={folder / 'munge' / 'munge.socket'}",
        f"StateSaveLocation={folder / 'state'}",
        f"SlurmdSpoolDir={folder / 'spool'}",
        f"SlurmctldPidFile={folder / 'slurmctld.pid'}",
        f"SlurmdPidFile={folder / 'slurmd.pid'}",
        f"SlurmctldLogFile={folder / 'log' / 'slurmctld.log'}",
        f"SlurmdLogFile={folder / 'log' / 'slurmd.log'}",
        "ProctrackType=proctrack/linuxproc",
        "TaskPlugin=task/none",
        "JobAcctGatherType=jobacct_gather/none",
        "AccountingStorageType=accounting_storage/none",
        "JobCompType=jobcomp/none",
        "SelectType=select/cons_tres",
        "SelectTypeParameters=CR_Core",
        "MpiDefault=none",
        "ReturnToService=2",
        "MinJobAge=600",  # finished jobs stay known to scontrol for the test's checks
        f"NodeName={node} NodeAddr=127.0.0.1 CPUs={os.cpu_count() or 1} RealMemory=2048 "
        "State=UNKNOWN",
        "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP",
        "",
    ])


def _start_daemon(cluster: Cluster, name: str, *args: str) -> None:
    """Start the daemon ``name`` in the foreground (a child of this process, reaped at stop)."""
    out = (cluster.folder / "log" / f"{name}.out.log").open("w")
    cluster.daemons.append(subprocess.Popen([cluster.bins[name], *args], env=cluster.env,
                                            stdout=out, stderr=subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL))
    out.close()


def _wait_for(cluster: Cluster, what: str, ready: Callable[[], bool]) -> None:
    """Poll ``ready()`` until true; fail with the daemons' logs if one dies or time runs out."""
    deadline = time.monotonic() + START_TIMEOUT_S
    while not ready():
        dead = [p.args[0] for p in cluster.daemons if p.poll() is not None]
        if dead or time.monotonic() > deadline:
            raise RuntimeError(f"the local SLURM cluster did not start ({what}; "
                               f"exited: {dead})\n{cluster.logs()}")
        time.sleep(0.25)


def _node_idle(cluster: Cluster) -> bool:
    """Whether sinfo answers and shows the one node idle."""
    done = subprocess.run([cluster.bins["sinfo"], "-h", "-N", "-o", "%t"], env=cluster.env,
                          capture_output=True, text=True, timeout=30)
    return done.returncode == 0 and done.stdout.split() == ["idle"]


def _start(cluster: Cluster) -> None:
    """Configure munge and SLURM in the cluster's folder and start them, until its node is idle."""
    folder = cluster.folder
    # munged wants its socket's folders searchable by all and its key private
    folder.chmod(0o755)
    for sub, mode in (("munge", 0o755), ("key", 0o700), ("state", 0o755), ("spool", 0o755),
                      ("log", 0o755)):
        (folder / sub).mkdir(mode=mode)
    key = folder / "key" / "munge.key"
    key.write_bytes(os.urandom(128))
    key.chmod(0o600)
    conf = folder / "slurm.conf"
    conf.write_text(_slurm_conf(folder, cluster.node, getpass.getuser()))
    cluster.env["SLURM_CONF"] = str(conf)
    sock = folder / "munge" / "munge.socket"
    _start_daemon(cluster, "munged", "--foreground", f"--socket={sock}", f"--key-file={key}",
                  f"--log-file={folder / 'log' / 'munged.log'}",
                  f"--pid-file={folder / 'munge' / 'munged.pid'}",
                  f"--seed-file={folder / 'munge' / 'munged.seed'}")
    _wait_for(cluster, "munged's socket", sock.exists)
    _start_daemon(cluster, "slurmctld", "-D", "-f", str(conf))
    _start_daemon(cluster, "slurmd", "-D", "-f", str(conf), "-N", cluster.node)
    _wait_for(cluster, f"node {cluster.node} idle in sinfo", lambda: _node_idle(cluster))


def _stop(cluster: Cluster) -> None:
    """Cancel the cluster's jobs and stop its daemons (node, controller, munge), each by pid."""
    if any(daemon.args[0] == cluster.bins["slurmctld"] for daemon in cluster.daemons):
        try:
            jobs = cluster.run("squeue", "-h", "-o", "%A").split()
            if jobs:
                cluster.run("scancel", *jobs)
        except (RuntimeError, subprocess.TimeoutExpired):
            pass
    for daemon in reversed(cluster.daemons):
        daemon.terminate()
        try:
            daemon.wait(timeout=15)
        except subprocess.TimeoutExpired:
            daemon.kill()
            daemon.wait(timeout=15)


@pytest.fixture(scope="session")
def slurm_cluster() -> Iterator[Cluster]:
    """A single-node SLURM cluster on this host, for the session; stopped and removed after."""
    bins = {name: _which(name) for name in DAEMONS + CLIENTS}
    missing = sorted(name for name, path in bins.items() if path is None)
    if missing:
        pytest.skip(f"SLURM is not installed here ({', '.join(missing)} missing): "
                    "apt-get install slurm-wlm munge (.ci/run does)")
    # not pytest's tmp_path: munged refuses a socket below a folder others cannot search
    folder = Path(tempfile.mkdtemp(prefix="tactile-slurm-"))
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "SBATCH_"))}
    cluster = Cluster(folder, socket.gethostname().split(".")[0], env, bins)
    try:
        _start(cluster)
        yield cluster
    finally:
        _stop(cluster)
        shutil.rmtree(folder, ignore_errors=True)


def test_two_slurm_jobs_share_one_cache(slurm_cluster, tmp_path):
    """``seed=0,1`` as two SLURM jobs on one shared ``data.root``: collected once, reused once."""
    sweep = tmp_path / "sweep"
    cmd = [sys.executable, str(ROOT / "run.py"), "-m", *LAUNCHER, "seed=0,1",
           "experiment=smoke", "stage=collect", "collect.progress=false",
           f"data.root={tmp_path / 'data'}", f"hydra.sweep.dir={sweep}"]
    try:
        done = subprocess.run(cmd, cwd=tmp_path, env=slurm_cluster.env, capture_output=True,
                              text=True, timeout=480)
    except subprocess.TimeoutExpired as error:
        raise AssertionError(f"the multirun did not finish\n{slurm_cluster.logs()}") from error
    assert done.returncode == 0, done.stderr[-3000:] + slurm_cluster.logs()

    jobs = [json.loads((sweep / str(j) / "results.json").read_text()) for j in (0, 1)]
    assert sorted(j["config"]["seed"] for j in jobs) == [0, 1]
    # one job collected, the other waited on the cache's lock (or came later) and reused it
    assert sorted(j["stages"]["collect"]["cached"] for j in jobs) == [False, True]
    assert jobs[0]["collect"]["demos_dir"] == jobs[1]["collect"]["demos_dir"]
    assert sum(j["collect"]["recorded"] for j in jobs) == (
        jobs[0]["collect"]["demos"] + jobs[0]["collect"]["cae_trials"])

    # they ran as SLURM jobs: submitit's folders are named by the job ids, which the
    # controller knows as completed array tasks with exit code 0
    # (the array's own folder, ``<id>``, holds its sbatch script)
    folders = sorted(p.name for p in (sweep / ".submitit").iterdir() if p.is_dir())
    ids = [name for name in folders if "_" in name]
    assert len(ids) == 2 and all(re.fullmatch(r"\d+_[01]", i) for i in ids), folders
    for job_id in ids:
        assert (sweep / ".submitit" / job_id / f"{job_id}_0_result.pkl").is_file()
        info = slurm_cluster.run("scontrol", "show", "job", "-o", job_id)
        assert "JobState=COMPLETED" in info and "ExitCode=0:0" in info, info
        assert f"NodeList={slurm_cluster.node}" in info and "Partition=debug" in info, info
