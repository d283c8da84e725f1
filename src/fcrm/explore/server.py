"""`fcrm explore`: a local web app on the standard library's threading HTTP server.

JSON endpoints; each browser session (a random id the page sends in X-Session) has its own
background job for the Floquet chart and the envelope, cancelled when a knob moves again.
"""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Any

from fcrm.config import Config
from fcrm.explore import compute
from fcrm.explore.compute import ControlError


@dataclass
class Job:
    """One background computation of one session."""

    kind: str
    cancel: threading.Event = field(default_factory=threading.Event)
    progress: float = 0.0
    result: dict | None = None
    error: str | None = None
    done: bool = False
    seq: int = 0


class Sessions:
    """Per-session job state: nothing is shared between sessions."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._jobs: dict[tuple[str, str], Job] = {}
        self._seq = 0

    def start(self, sid: str, kind: str, target) -> Job:
        with self._lock:
            old = self._jobs.get((sid, kind))
            if old is not None:
                old.cancel.set()
            self._seq += 1
            job = Job(kind=kind, seq=self._seq)
            self._jobs[(sid, kind)] = job

        def run() -> None:
            try:
                job.result = target(job)
            except Exception as exc:  # a failing job reports, the server keeps serving
                job.error = f"{type(exc).__name__}: {exc}"
            job.done = True

        threading.Thread(target=run, daemon=True).start()
        return job

    def get(self, sid: str, kind: str) -> Job | None:
        with self._lock:
            return self._jobs.get((sid, kind))


def make_handler(base: Config, sessions: Sessions, axial_amplitude: float | None = None):
    """The request handler class. axial_amplitude [m/s^2]: the page's initial a0 (None:
    compute.default_axial_amplitude, 1.2x mode 1's threshold, to 3 significant digits)."""
    # a computed initial value is shown as a person would type it (3 significant digits: 24.2
    # m/s^2, not 24.22941754); the config's own values keep 6 (float noise such as a width
    # derived from A and I goes, the user's digits stay)
    a0_default = (compute.round_significant(compute.default_axial_amplitude(_section_base(base)))
                  if axial_amplitude is None else float(axial_amplitude))
    page = resources.files("fcrm.explore").joinpath("static/index.html").read_bytes()

    class Handler(BaseHTTPRequestHandler):
        server_version = "fcrm-explore"

        def log_message(self, *args: Any) -> None:  # quiet
            return

        def _send(self, code: int, body: bytes, ctype: str = "application/json") -> None:
            self.send_response(code)
            self.send_header("Content-Type", ctype)
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            self.wfile.write(body)

        def _json(self, code: int, obj: Any) -> None:
            from fcrm.jsonable import to_jsonable

            self._send(code, json.dumps(to_jsonable(obj)).encode())

        def do_GET(self) -> None:  # noqa: N802
            path = self.path.split("?", 1)[0]
            if path in ("/", "/index.html"):
                self._send(200, page, "text/html; charset=utf-8")
            elif path.startswith("/api/job/"):
                kind = path.rsplit("/", 1)[-1]
                job = sessions.get(self.headers.get("X-Session", ""), kind)
                if job is None:
                    self._json(404, {"error": "no job"})
                    return
                self._json(200, {"seq": job.seq, "progress": job.progress, "done": job.done,
                                 "cancelled": job.cancel.is_set(), "error": job.error,
                                 "result": job.result if job.done else None})
            elif path == "/api/defaults":
                b = _section_base(base)
                r6 = compute.round_significant
                self._json(200, {"controls": {
                    "payload_mass": r6(base.payload.mass, 6),
                    "payload_rotary_inertia": r6(base.payload.rotary_inertia, 6),
                    "damping_ratio": r6(base.damping.ratios([1.0])[0], 6),
                    "beam_length": r6(b.beam.length, 6), "beam_width": r6(b.beam.width, 6),
                    "beam_thickness": r6(b.beam.thickness, 6),
                    "modes": base.model.modes, "formulation": base.model.formulation,
                    "axial_amplitude": r6(a0_default, 6),
                    "lateral_amplitude": r6(base.excitation.lateral_amplitude, 6),
                    "mode": 1}})
            else:
                self._json(404, {"error": f"not found: {path}"})

        def do_POST(self) -> None:  # noqa: N802
            path = self.path.split("?", 1)[0]
            sid = self.headers.get("X-Session", "")
            try:
                n = int(self.headers.get("Content-Length", "0"))
            except ValueError:
                n = -1
            if not 0 <= n <= compute.MAX_BODY_BYTES:
                # refuse before reading: the body's size is the client's to choose
                self.close_connection = True
                self._json(413, {"ok": False, "control": None,
                                 "error": f"request body: Content-Length must be 0.."
                                          f"{compute.MAX_BODY_BYTES} bytes (got "
                                          f"{self.headers.get('Content-Length')!r})"})
                return
            try:
                params = json.loads(self.rfile.read(n) or b"{}")
                if not isinstance(params, dict):
                    raise ValueError("body must be a JSON object")
            except (ValueError, RecursionError) as exc:  # RecursionError: absurd nesting
                self._json(400, {"ok": False, "control": None, "error": str(exc)})
                return
            kind = path.rsplit("/", 1)[-1]
            try:
                cfg, mode = compute.parse_params(_section_base(base), params)
                n = compute.chart_size(params) if kind == "chart" else 0
                rng = compute.branch_range(params) if kind == "branch" else None
            except ControlError as exc:
                self._json(200, {"ok": False, "control": exc.control, "error": str(exc)})
                return
            if path == "/api/panels":
                t0 = time.perf_counter()
                from fcrm.rom import build_rom

                rom = build_rom(cfg)
                out = {"ok": True, "modes": compute.modes_panel(cfg),
                       "summary": compute.summary_panel(rom),
                       "frc": compute.frc_panel(rom, mode, cfg.excitation.axial_amplitude)}
                out["elapsed_ms"] = 1e3 * (time.perf_counter() - t0)
                self._json(200, out)
            elif path in ("/api/chart", "/api/envelope", "/api/branch"):
                if not sid:
                    self._json(400, {"ok": False, "control": None, "error": "missing X-Session"})
                    return

                def target(job: Job) -> dict | None:
                    def prog(v: float) -> None:
                        job.progress = v

                    if kind == "chart":
                        from fcrm.rom import build_rom

                        return compute.chart_panel(build_rom(cfg), cfg, n, job.cancel, prog)
                    if kind == "branch":
                        return compute.branch_panel(cfg, mode, rng, job.cancel, prog)
                    return compute.envelope_panel(cfg, job.cancel, prog)

                job = sessions.start(sid, kind, target)
                self._json(200, {"ok": True, "seq": job.seq})
            else:
                self._json(404, {"ok": False, "error": f"not found: {path}"})

    return Handler


def _section_base(base: Config) -> Config:
    """The base config with its section given as width/thickness (the page's controls)."""
    if base.beam.width is not None:
        return base
    a, i = base.beam.section_area, base.beam.section_second_moment
    t = (12 * i / a) ** 0.5
    return base.with_overrides({"beam.width": a / t, "beam.thickness": t})


def create_server(base: Config, host: str = "127.0.0.1", port: int = 8765,
                  axial_amplitude: float | None = None) -> ThreadingHTTPServer:
    """A ready (not yet serving) explorer server bound to host:port (port 0: any free).

    axial_amplitude [m/s^2]: the page's initial axial amplitude; None (the default) opens at
    1.2x mode 1's parametric threshold so the first screen shows the resonance."""
    srv = ThreadingHTTPServer((host, port), make_handler(base, Sessions(), axial_amplitude))
    srv.daemon_threads = True
    return srv
