"""The playground's web server: a Starlette app over :mod:`hazardworld_agents.playground.sessions`.

JSON API (every error is ``{"error": message}`` with a 4xx/5xx status; the page shows the message):

| route | body | answer |
|---|---|---|
| ``GET /`` | | the page (``static/index.html``; every asset is served from the package) |
| ``GET /api/config`` | | env, dropdown choices, reader, players, limits |
| ``POST /api/parse`` | ``{"text"}`` | ``{"readings": [...]}``: one per line of the text |
| ``POST /api/session`` | | a new session id and the config |
| ``POST /api/session/{id}/run`` | ``{"text", "specs", "seed"?}`` | starts an episode; the state |
| ``POST /api/session/{id}/step`` | ``{"n"}`` | ``n`` steps of every pane; the state |
| ``POST /api/session/{id}/reset`` | ``{"seed"?}`` | the same constraints on a new map seed; the state |
| ``GET /api/session/{id}/state`` | | the state |
| ``POST /api/session/{id}/heartbeat`` | | keeps the session alive |
| ``POST /api/session/{id}/close`` | | frees it (the page sends this when its tab closes) |

Requests run in worker threads, each session behind its own lock.
"""

from __future__ import annotations

import contextlib
import json
import socket
from collections.abc import AsyncIterator, Callable, Sequence
from pathlib import Path
from typing import Any

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from hazardworld.constraints.specs import DOMAINS
from hazardworld_agents.playground.config import PlaygroundConfig
from hazardworld_agents.playground.players import Player, grid_players, robot_players
from hazardworld_agents.playground.reading import (
    InputError,
    Reader,
    SpecPhrases,
    check_specs,
    domain_choices,
    split_texts,
)
from hazardworld_agents.playground.sessions import Session, SessionGone, SessionStore, TooManySessions, check_seed

STATIC = Path(__file__).resolve().parent / "static"
ROBOT_PARSER = "polco-minilm-ft"  # the one interpreter with robot heads
LOCK_TIMEOUT_S = 30.0


def make_reader(config: PlaygroundConfig) -> Reader:
    from hazardworld_agents.playground.reading import InterpreterReader, best_interpreter, corpus_reader
    from hazardworld_agents.polco import available_interpreters, load_interpreter

    if config.env == "robot":
        if ROBOT_PARSER not in available_interpreters():
            return corpus_reader("robot")
        return InterpreterReader(load_interpreter(ROBOT_PARSER, "robot"), ROBOT_PARSER, config.unsure_below,
                                 DOMAINS["robot"])

    interp, ranked = best_interpreter(available_interpreters(), load_interpreter, config.interpreter)
    name = interp.name or ranked[0]
    return InterpreterReader(interp, name, config.unsure_below, DOMAINS["grid"])


def default_players(env: str) -> list[Player]:
    return grid_players() if env == "grid" else robot_players()


class Playground:
    """The app's state: config, reader, sessions; each method is one route's work (run in a thread)."""

    def __init__(self, config: PlaygroundConfig, reader: Reader, players: Sequence[Player],
                 clock: Callable[[], float] | None = None) -> None:
        self.config, self.reader, self.players = config, reader, list(players)
        kwargs = {} if clock is None else {"clock": clock}
        self.sessions = SessionStore(config.env, self.players, config.max_sessions, config.session_ttl_s, **kwargs)
        self.domain = DOMAINS[config.env]
        self.phrase = SpecPhrases(config.env)

    def describe(self) -> dict[str, Any]:
        c = self.config
        return {
            "env": c.env,
            "choices": domain_choices(self.domain),
            "reader": {"name": self.reader.name, "description": self.reader.description},
            "players": [p.describe() for p in self.players],
            "limits": {"max_text_chars": c.max_text_chars, "max_constraints": c.max_constraints,
                       "max_steps_per_request": c.max_steps_per_request},
            "heartbeat_s": c.heartbeat_s,
            "unsure_below": c.unsure_below,
        }

    def parse(self, body: dict[str, Any]) -> dict[str, Any]:
        texts = split_texts(body.get("text"), self.config.max_text_chars, self.config.max_constraints)
        return {"readings": [r.to_json() for r in self.reader.read(texts)]}

    def run(self, session: Session, body: dict[str, Any]) -> dict[str, Any]:
        from hazardworld_agents.playground.sessions import make_setup

        texts = split_texts(body.get("text"), self.config.max_text_chars, self.config.max_constraints)
        specs = check_specs(body.get("specs"), len(texts), self.domain)
        readings = self.reader.read(texts)  # again, server side: what the agents read follows from it
        seed = self._seed(body)
        session.start(make_setup(readings, specs, self.phrase, self.domain), seed)
        return session.state()

    def step(self, session: Session, body: dict[str, Any]) -> dict[str, Any]:
        n = body.get("n", 1)
        limit = self.config.max_steps_per_request
        if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= limit:
            raise InputError(f"steps per request must be an integer in 1..{limit}, got {n!r}")
        session.step(n)
        return session.state()

    def reset(self, session: Session, body: dict[str, Any]) -> dict[str, Any]:
        if session.setup is None:
            raise InputError("Run an episode first: read a constraint, then press Run.")
        session.start(session.setup, self._seed(body))
        return session.state()

    def _seed(self, body: dict[str, Any]) -> int:
        seed = body.get("seed")
        return self.sessions.new_seed() if seed is None else check_seed(seed)


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


async def _body(request: Request) -> dict[str, Any]:
    raw = await request.body()
    if not raw.strip():
        return {}
    try:
        data = json.loads(raw)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"the request body is not JSON: {exc}") from exc
    if not isinstance(data, dict):
        raise InputError(f"the request body must be a JSON object, got {type(data).__name__}")
    return data


def create_app(config: PlaygroundConfig | None = None, reader: Reader | None = None,
               players: Sequence[Player] | None = None, clock: Callable[[], float] | None = None) -> Starlette:
    """The ASGI app. `reader` and `players` default to the shipped ones for ``config.env``."""
    config = config or PlaygroundConfig()
    pg = Playground(config, reader or make_reader(config), players or default_players(config.env), clock)

    def guarded(work: Callable[..., dict[str, Any]], with_session: bool) -> Callable[[Request], Any]:
        async def endpoint(request: Request) -> Response:
            try:
                body = await _body(request) if request.method == "POST" else {}

                def job() -> dict[str, Any]:
                    if not with_session:
                        return work(body)
                    session = pg.sessions.get(request.path_params["sid"])
                    if not session.lock.acquire(timeout=LOCK_TIMEOUT_S):
                        raise TimeoutError("this episode is busy with an earlier request; try again")
                    try:
                        return work(session, body)
                    finally:
                        session.lock.release()

                return JSONResponse(await run_in_threadpool(job))
            except InputError as exc:
                return _error(400, str(exc))
            except SessionGone:
                return _error(404, "This episode was closed or expired (no heartbeat); reload the page.")
            except TooManySessions as exc:
                return _error(503, str(exc))
            except TimeoutError as exc:
                return _error(409, str(exc))

        return endpoint

    def create(body: dict[str, Any]) -> dict[str, Any]:
        return {"session": pg.sessions.create().id, **pg.describe()}

    def heartbeat(session: Session, body: dict[str, Any]) -> dict[str, Any]:
        return {"ok": True}

    def state(session: Session, body: dict[str, Any]) -> dict[str, Any]:
        return session.state()

    async def close(request: Request) -> Response:
        closed = await run_in_threadpool(pg.sessions.close, request.path_params["sid"])
        return JSONResponse({"closed": closed})

    async def index(request: Request) -> Response:
        return FileResponse(STATIC / "index.html", media_type="text/html")

    async def describe(request: Request) -> Response:
        return JSONResponse(pg.describe())

    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        yield
        await run_in_threadpool(pg.sessions.close_all)

    routes = [
        Route("/", index),
        Route("/api/config", describe),
        Route("/api/parse", guarded(pg.parse, False), methods=["POST"]),
        Route("/api/session", guarded(create, False), methods=["POST"]),
        Route("/api/session/{sid}/run", guarded(pg.run, True), methods=["POST"]),
        Route("/api/session/{sid}/step", guarded(pg.step, True), methods=["POST"]),
        Route("/api/session/{sid}/reset", guarded(pg.reset, True), methods=["POST"]),
        Route("/api/session/{sid}/state", guarded(state, True)),
        Route("/api/session/{sid}/heartbeat", guarded(heartbeat, True), methods=["POST"]),
        Route("/api/session/{sid}/close", close, methods=["POST"]),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    app = Starlette(routes=routes, lifespan=lifespan)
    app.state.playground = pg
    return app


def listening_socket(host: str, port: int) -> socket.socket:
    """A bound, listening socket (so the address printed is already served); a clear error when it is taken."""
    sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise ValueError(f"cannot listen on {host} port {port}: {exc.strerror or exc}; pick another --port") from exc
    sock.listen(128)
    return sock


def serve(config: PlaygroundConfig, host: str = "127.0.0.1", port: int = 8765) -> None:
    """Load the reader and agents, then serve until Ctrl-C (uvicorn stops cleanly on SIGINT)."""
    import uvicorn

    sock = listening_socket(host, port)
    print(f"loading the {config.env} playground ...", flush=True)
    app = create_app(config)
    pg: Playground = app.state.playground
    print(f"reader: {pg.reader.description}", flush=True)
    for p in pg.players:
        print(f"pane: {p.label}", flush=True)
    if host not in ("127.0.0.1", "localhost", "::1"):
        print(f"warning: {host} is not the loopback address: anyone who can reach it can open episodes", flush=True)
    bound = sock.getsockname()[1]
    shown = f"[{host}]" if ":" in host else host
    print(f"HazardWorld playground on http://{shown}:{bound}/  (Ctrl-C stops it)", flush=True)
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning"))
    try:
        server.run(sockets=[sock])
    except KeyboardInterrupt:
        pass  # uvicorn shuts down gracefully, then re-raises the Ctrl-C it captured
    finally:
        sock.close()
    print("playground stopped", flush=True)
