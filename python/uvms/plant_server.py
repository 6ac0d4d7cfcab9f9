"""``uvms plant-server``: the C++ simulator (through the bindings) as an external plant that
answers the UDP protocol of ``uvms-rt --plant udp://127.0.0.1:PORT``.

Protocol (version 2, little-endian, packed; ``cpp/include/uvms/rt/plant_interface.hpp``):
a 20-byte header ``magic "UVMS", uint16 version, uint16 type, uint32 n_links, uint64 seq``;
HELLO (1) carries ``uint32 n_thrusters`` (m, 0 for the ideal actuator), resets the plant and is
answered with STATE seq 0; STATE (2) carries
``float64 t, p0_W[3], Q0[4], nu0[6], q[n], qdot[n]; int64 plant_ns``; COMMAND (3) carries
``float64 h0[6], tau[n], thrust[m]; uint64 flags`` and is answered with STATE seq + 1 after one
control period of simulation; BYE (4) ends a run; ERROR (5), server to client, carries the
reason as UTF-8 text: a HELLO of another protocol version, chain size or thruster count than
the server's scenario, or a COMMAND of another length, is answered with it (the client's
handshake stops with that message).

With thrusters (the scenario's ``thrusters:`` section) the vehicle is pushed by the plant's
thruster model (:class:`uvms.ThrusterBank`: clamp, dead band, rotor lag, thrust map) driven by the
COMMAND's thrusts, stepped with the simulator (h0 is then informative); the scenario's thruster
faults act on the in-process plant of ``uvms-rt`` only, the server's thrusters stay healthy.

Loopback only (binds 127.0.0.1). A bounded run: the server stops by itself after
``idle_timeout`` seconds without packets, or after ``max_runs`` BYEs. Packet loss and delay can
be injected (``drop``, ``delay_us``) to test the client's timeouts and safe command.
A command that makes the simulator diverge is answered with the last finite state carrying the
first non-finite value (``DivergenceError.quantity``), so that the client's non-finite check
stops it safely; the simulator itself keeps its last finite state.
"""

from __future__ import annotations

import math
import random
import socket
import struct
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core

HEADER = struct.Struct("<4sHHIQ")
VERSION = 2
HELLO, STATE, COMMAND, BYE, ERROR = 1, 2, 3, 4, 5


@dataclass
class ServerStats:
    """Counters of one server session."""

    commands: int = 0
    hellos: int = 0
    byes: int = 0
    dropped: int = 0
    delayed: int = 0
    bad_packets: int = 0
    diverged: int = 0
    wall_time_s: float = 0.0


class ServerInterrupted(KeyboardInterrupt):
    """Ctrl-C while serving: the socket is closed; ``stats`` are the session's until then."""

    def __init__(self, stats: ServerStats) -> None:
        super().__init__(f"plant server interrupted after {stats.commands} commands")
        self.stats = stats


def _check(name: str, value: object, ok: Callable[[float], bool], what: str) -> None:
    """ValueError naming the argument unless value is a number (not a bool) and ok(value)."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not ok(value):
        raise ValueError(f"{name}: must be {what} (got {value!r})")


def serve(
    cs: Any,
    port: int,
    *,
    idle_timeout: float = 10.0,
    max_runs: int = 0,
    drop: float = 0.0,
    delay_us: float = 0.0,
    delay_prob: float = 1.0,
    seed: int = 1,
    ready: Callable[[int], None] | None = None,
) -> ServerStats:
    """Serve the plant of ``cs`` on udp://127.0.0.1:port (0: any free port, given to ``ready``).

    ``max_runs`` 0 means no limit. Ctrl-C closes the socket and raises :class:`ServerInterrupted`
    (a KeyboardInterrupt) with the session's counters."""
    _check(
        "port", port, lambda v: isinstance(v, int) and 0 <= v <= 65535, "an integer in [0, 65535]"
    )
    _check("idle_timeout", idle_timeout, lambda v: 0 < v < math.inf, "a finite number > 0 [s]")
    _check("max_runs", max_runs, lambda v: isinstance(v, int) and v >= 0, "an integer >= 0")
    _check("drop", drop, lambda v: 0.0 <= v <= 1.0, "in [0, 1]")
    _check("delay_us", delay_us, lambda v: 0.0 <= v < math.inf, "a finite number >= 0 [us]")
    _check("delay_prob", delay_prob, lambda v: 0.0 <= v <= 1.0, "in [0, 1]")
    n = len(cs.initial.q)
    substeps = int(cs.plant_substeps)
    dt_plant = cs.dt / substeps  # as the C++ closed loop computes it
    sim = _core.Simulator(_core.ChainModel(cs.plant), dt_plant)
    thr = cs.thrusters
    m = len(thr.layout) if thr.active else 0
    bank = _core.ThrusterBank(thr.layout) if m else None
    rng = random.Random(seed)
    stats = ServerStats()
    cmd_size = HEADER.size + 8 * (6 + n + m) + 8

    def reset() -> None:
        sim.set_state(cs.initial)
        sim.set_time(0.0)
        if bank is not None:
            bank.reset()

    def error_packet(seq: int, reason: str) -> bytes:
        return HEADER.pack(b"UVMS", VERSION, ERROR, n, seq) + reason.encode()

    ours = f"n_links {n}, thrusters {m}" + (f" (layout '{thr.layout.name}')" if m else "")

    offsets = {"p0_W": 1, "Q0": 4, "nu0": 8, "q": 14, "qdot": 14 + n}

    def state_packet(seq: int, plant_ns: int, diverged: Any = None) -> bytes:
        x = sim.state
        body = np.concatenate(([sim.time], x.p0_W, x.Q0, x.nu0, x.q, x.qdot)).astype("<f8")
        if diverged is not None:  # the value the simulator did not keep, for the client to see
            field, index = diverged.quantity.rstrip("]").split("[")
            body[offsets[field] + int(index)] = diverged.value
        return (
            HEADER.pack(b"UVMS", VERSION, STATE, n, seq)
            + body.tobytes()
            + struct.pack("<q", plant_ns)
        )

    reset()
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    t_start = time.monotonic()
    try:
        sock.bind(("127.0.0.1", port))
        sock.settimeout(0.1)
        if ready is not None:
            ready(int(sock.getsockname()[1]))
        last = time.monotonic()
        while True:
            try:
                data, addr = sock.recvfrom(65536)
            except TimeoutError:
                if time.monotonic() - last > idle_timeout:
                    break
                continue
            last = time.monotonic()
            if addr[0] != "127.0.0.1" or len(data) < HEADER.size:
                stats.bad_packets += 1
                continue
            magic, version, kind, n_links, seq = HEADER.unpack_from(data)
            if magic != b"UVMS":
                stats.bad_packets += 1
                continue
            if version != VERSION or n_links != n:
                stats.bad_packets += 1
                if kind == HELLO:  # say why instead of leaving the client to time out
                    why = (
                        f"protocol version {version}, this server speaks version {VERSION}"
                        if version != VERSION
                        else f"the client's chain has n_links {n_links}, "
                        f"the server's scenario {ours}"
                    )
                    sock.sendto(error_packet(seq, why), addr)
                continue
            if kind == HELLO:
                hello_m = (
                    struct.unpack_from("<I", data, HEADER.size)[0]
                    if len(data) == HEADER.size + 4
                    else None
                )
                if hello_m != m:
                    stats.bad_packets += 1
                    told = "no thruster count" if hello_m is None else f"thrusters {hello_m}"
                    sock.sendto(
                        error_packet(
                            seq, f"the client's run has {told}, the server's scenario {ours}"
                        ),
                        addr,
                    )
                    continue
                stats.hellos += 1
                reset()
                sock.sendto(state_packet(0, 0), addr)
            elif kind == COMMAND and len(data) != cmd_size:
                stats.bad_packets += 1
                sock.sendto(
                    error_packet(
                        seq,
                        f"COMMAND of {len(data)} bytes, expected {cmd_size} for the server's "
                        f"scenario ({ours})",
                    ),
                    addr,
                )
            elif kind == COMMAND:
                stats.commands += 1
                h0 = np.frombuffer(data, "<f8", 6, HEADER.size)
                tau = np.frombuffer(data, "<f8", n, HEADER.size + 48)
                thrust = np.frombuffer(data, "<f8", m, HEADER.size + 8 * (6 + n))
                t0 = time.perf_counter_ns()
                diverged = None
                try:
                    for _ in range(substeps):
                        # with thrusters the vehicle gets the thruster model's wrench
                        sim.step(h0 if bank is None else bank.step(thrust, dt_plant), tau)
                except ValueError:  # a non-finite command: hold the state
                    stats.bad_packets += 1
                except _core.DivergenceError as e:
                    stats.diverged += 1
                    diverged = e
                plant_ns = time.perf_counter_ns() - t0
                if drop > 0.0 and rng.random() < drop:
                    stats.dropped += 1
                    continue
                if delay_us > 0.0 and rng.random() < delay_prob:
                    stats.delayed += 1
                    time.sleep(delay_us * 1e-6)
                sock.sendto(state_packet(seq + 1, plant_ns, diverged), addr)
            elif kind == BYE:
                stats.byes += 1
                if max_runs and stats.byes >= max_runs:
                    break
            else:
                stats.bad_packets += 1
    except KeyboardInterrupt:
        raise ServerInterrupted(stats) from None
    finally:
        sock.close()
        stats.wall_time_s = time.monotonic() - t_start
    return stats


def announce(port: int) -> None:
    """Print the address served (the first stdout line; tests read it with --port 0)."""
    print(f"uvms plant-server: listening on udp://127.0.0.1:{port}", flush=True)
    sys.stdout.flush()
