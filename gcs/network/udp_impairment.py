"""A seeded UDP impairment proxy for loopback MAVLink links (the tests, and `gcs fly
--udp-loss` / `--udp-delay-ms`): drop, duplicate, reorder and delay datagrams in each direction,
and black-hole one vehicle for a while.

The vehicles send to ``listen_port`` (the port they take for the gcs); the proxy forwards each
vehicle's datagrams to the gcs at ``gcs_port`` from a socket of that vehicle's own, so the gcs's
replies on that socket go back to that vehicle's source address. Loopback only. It is bounded:
it stops by itself after ``max_packets`` datagrams or ``max_seconds`` wall seconds.

    with ImpairmentProxy(P, P2, down=Impairment(drop=0.3), up=Impairment(drop=0.3), seed=1):
        ...   # sims send to P, the gcs listens on udpin://127.0.0.1:P2
"""

from __future__ import annotations

import heapq
import random
import select
import socket
import threading
import time
from dataclasses import dataclass, field

LOOPBACK = "127.0.0.1"


@dataclass(frozen=True)
class Impairment:
    """What happens to datagrams in one direction (probabilities per datagram, 0..1)."""

    drop: float = 0.0
    duplicate: float = 0.0
    reorder: float = 0.0  # held back by reorder_s so that later datagrams overtake it
    reorder_s: float = 0.02
    delay_s: float = 0.0  # fixed one-way delay
    jitter_s: float = 0.0  # plus uniform 0..jitter_s


@dataclass
class DirectionStats:
    """Counters for one direction."""

    received: int = 0
    sent: int = 0
    dropped: int = 0
    duplicated: int = 0
    reordered: int = 0
    blackholed: int = 0


@dataclass
class ProxyStats:
    """Counters: down = vehicle → gcs, up = gcs → vehicle."""

    down: DirectionStats = field(default_factory=DirectionStats)
    up: DirectionStats = field(default_factory=DirectionStats)


class ImpairmentProxy:
    """Runs in a daemon thread from start() (or ``with``) until stop(), max_packets or
    max_seconds, whichever comes first."""

    def __init__(
        self,
        listen_port: int,
        gcs_port: int,
        *,
        down: Impairment | None = None,
        up: Impairment | None = None,
        seed: int = 0,
        max_packets: int = 500_000,
        max_seconds: float = 120.0,
    ) -> None:
        self.down, self.up = down or Impairment(), up or Impairment()
        self.gcs = (LOOPBACK, gcs_port)
        self.max_packets = max_packets
        self.max_seconds = max_seconds
        self.stats = ProxyStats()
        self._rng_down = random.Random(seed * 2 + 1)
        self._rng_up = random.Random(seed * 2 + 2)
        self.front = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.front.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self.front.bind((LOOPBACK, listen_port))
        self.front.setblocking(False)
        self._back: dict[tuple[str, int], socket.socket] = {}  # vehicle address -> socket
        self._vehicle_of: dict[int, tuple[str, int]] = {}  # back socket fd -> vehicle address
        self._queue: list[tuple[float, int, socket.socket, tuple[str, int], bytes]] = []
        self._n = 0
        self._blackhole: dict[int, float] = {}  # vehicle UDP port -> wall time it ends
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.finished_by = ""

    def __enter__(self) -> ImpairmentProxy:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def start(self) -> None:
        """Start forwarding in a daemon thread."""
        self._thread = threading.Thread(target=self._run, name="udp-impairment", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop forwarding and close every socket."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(5.0)
            self._thread = None
        for s in [self.front, *self._back.values()]:
            s.close()

    def blackhole(self, vehicle_port: int, seconds: float) -> None:
        """Drop everything from and to the vehicle at this UDP port for ``seconds``."""
        with self._lock:
            self._blackhole[vehicle_port] = time.monotonic() + seconds

    def _holed(self, addr: tuple[str, int], now: float) -> bool:
        with self._lock:
            return self._blackhole.get(addr[1], 0.0) > now

    def _run(self) -> None:
        t_end = time.monotonic() + self.max_seconds
        while not self._stop.is_set():
            now = time.monotonic()
            if now > t_end:
                self.finished_by = "max_seconds"
                return
            if self.stats.down.received + self.stats.up.received >= self.max_packets:
                self.finished_by = "max_packets"
                return
            self._release(now)
            wait = 0.05 if not self._queue else max(0.0, min(0.05, self._queue[0][0] - now))
            socks = [self.front, *self._back.values()]
            ready, _, _ = select.select(socks, [], [], wait)
            for s in ready:
                self._read(s, time.monotonic())
        self.finished_by = self.finished_by or "stop"

    def _read(self, s: socket.socket, now: float) -> None:
        for _ in range(64):
            try:
                data, addr = s.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                continue  # an ICMP error of an earlier send
            if addr[0] != LOOPBACK:
                continue
            if s is self.front:
                back = self._back.get(addr)
                if back is None:
                    back = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                    back.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
                    back.bind((LOOPBACK, 0))
                    back.setblocking(False)
                    self._back[addr] = back
                    self._vehicle_of[back.fileno()] = addr
                self._impair(
                    data, back, self.gcs, self.down, self._rng_down, self.stats.down, now, addr
                )
            else:
                vehicle = self._vehicle_of[s.fileno()]
                self._impair(
                    data, self.front, vehicle, self.up, self._rng_up, self.stats.up, now, vehicle
                )

    def _impair(
        self,
        data: bytes,
        out: socket.socket,
        dest: tuple[str, int],
        imp: Impairment,
        rng: random.Random,
        st: DirectionStats,
        now: float,
        vehicle: tuple[str, int],
    ) -> None:
        st.received += 1
        if self._holed(vehicle, now):
            st.blackholed += 1
            return
        if rng.random() < imp.drop:
            st.dropped += 1
            return
        copies = 1
        if rng.random() < imp.duplicate:
            copies, st.duplicated = 2, st.duplicated + 1
        for _ in range(copies):
            delay = imp.delay_s + (rng.random() * imp.jitter_s if imp.jitter_s else 0.0)
            if rng.random() < imp.reorder:
                delay += imp.reorder_s
                st.reordered += 1
            if delay <= 0 and not self._queue:
                self._send(out, dest, data, st)
            else:
                self._n += 1
                heapq.heappush(self._queue, (now + delay, self._n, out, dest, data))

    def _release(self, now: float) -> None:
        while self._queue and self._queue[0][0] <= now:
            _, _, out, dest, data = heapq.heappop(self._queue)
            st = self.stats.down if dest == self.gcs else self.stats.up
            self._send(out, dest, data, st)

    def _send(self, out: socket.socket, dest: tuple[str, int], data: bytes, st) -> None:
        try:
            out.sendto(data, dest)
            st.sent += 1
        except OSError:
            pass  # the far end is gone (ICMP): a lossy link drops it
