"""Shared fixtures of the Python suite (STYLE.md §8): a deterministic rng, the paper's models and
random states."""

from __future__ import annotations

import signal
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pytest
import uvms

# the helper module pin_oracle.py sits next to the tests
_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)

SEED = 1234


@pytest.fixture
def rng() -> np.random.Generator:
    """A fresh generator with the fixed seed for every test (deterministic)."""
    return np.random.default_rng(SEED)


@pytest.fixture(scope="session")
def paper_model() -> uvms.ChainModel:
    """The case study of Sec. 4: NPS AUV II + six-joint arm, current of Eq. (19)."""
    return uvms.model("paper")


@pytest.fixture(scope="session")
def paper_dry_model() -> uvms.ChainModel:
    """The dry variant of the case study (rigid-body dynamics only)."""
    return uvms.model("paper_dry")


def random_unit_quaternion(rng: np.random.Generator) -> np.ndarray:
    """Uniformly distributed unit quaternion [eta, eps] (scalar first)."""
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    return uvms.quat_to_rotation(random_unit_quaternion(rng))


def random_state(
    model: uvms.ChainModel, rng: np.random.Generator, speed: float = 1.0
) -> uvms.State:
    """A random state of `model`: pose anywhere near the origin, twists of size ~speed."""
    n = model.n_links
    return uvms.State(
        n,
        p0_W=rng.uniform(-5.0, 5.0, 3),
        Q0=random_unit_quaternion(rng),
        nu0=speed * rng.normal(size=6),
        q=rng.uniform(-np.pi, np.pi, n),
        qdot=speed * rng.normal(size=n),
    )


@pytest.fixture
def make_state() -> Callable[..., uvms.State]:
    """Factory fixture: make_state(model, rng, speed=1.0) -> a random State."""
    return random_state


@pytest.fixture
def interrupt() -> Callable[..., tuple[int, str, str]]:
    """Ctrl-C on a command once it is ready: ``interrupt(cmd, ready)`` starts `cmd` (stdout and
    stderr piped, text), calls ``ready(proc)`` (it reads what it waits for and fails the test if
    that does not come), sends SIGINT and returns (returncode, stdout, stderr) of what followed.
    A process still alive at the end, whatever failed, is killed."""

    def run(
        cmd: Sequence[str], ready: Callable[[subprocess.Popen[str]], object], timeout: float = 60
    ) -> tuple[int, str, str]:
        # the child gets SIGINT's default action, as from a terminal: a test run started in the
        # background by a shell without job control inherits SIGINT ignored, which Python keeps
        proc = subprocess.Popen(
            cmd,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )
        try:
            ready(proc)
            proc.send_signal(signal.SIGINT)
            out, err = proc.communicate(timeout=timeout)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.communicate()
        return proc.returncode, out, err

    return run
