"""The playground's JSON API through Starlette's test client: parse, run, step, reset, sessions, errors."""

from __future__ import annotations

import base64
import io
import re
import threading
import time

import numpy as np
import pytest

from hazardworld import datasets
from hazardworld.constraints.specs import Relational, spec_from_json
from hazardworld.datasets import ConstraintText
from hazardworld.envs.grid.layout import ENTITY_CODES
from hazardworld_agents.playground.config import PlaygroundConfig
from hazardworld_agents.playground.panes import make_env
from hazardworld_agents.playground.players import polco_submission
from hazardworld_agents.playground.server import STATIC, create_app
from tests.playground.helpers import LAVA, LAVA_SPEC


def _session(client) -> str:
    r = client.post("/api/session")
    assert r.status_code == 200, r.text
    return r.json()["session"]


def _run(client, sid: str, text: str = LAVA, specs=None, seed: int | None = 11):
    return client.post(f"/api/session/{sid}/run", json={"text": text, "specs": specs or [LAVA_SPEC], "seed": seed})


def _cells(pairs) -> set[tuple[int, int]]:
    return {(int(x), int(y)) for x, y in pairs}


# -- the page and its assets ------------------------------------------------------------------


def test_the_page_and_every_asset_come_from_the_package(client) -> None:
    page = client.get("/")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert '<script src="/static/app.js">' in page.text and 'href="/static/style.css"' in page.text
    for name, kind in (("app.js", "javascript"), ("style.css", "text/css")):
        r = client.get(f"/static/{name}")
        assert r.status_code == 200 and kind in r.headers["content-type"]
    for path in STATIC.iterdir():  # no CDN: nothing is fetched from another host
        assert not re.search(r"(https?:)?//[a-z0-9.-]+\.[a-z]{2,}/", path.read_text("utf-8")), path.name


def test_config_lists_the_dropdown_choices_and_honest_labels(client) -> None:
    cfg = client.get("/api/config").json()
    assert cfg["env"] == "grid" and cfg["choices"]["budgets"] == [0, 1, 2, 3, 4, 5]
    assert cfg["choices"]["entities"] == ["lava", "water", "grass"] and cfg["choices"]["orders"] == ["after", "before"]
    assert cfg["reader"]["name"] == "polco-lstm" and "0.55" in cfg["reader"]["description"]
    labels = [p["label"] for p in cfg["players"]]
    assert labels[0].startswith("POLCO") and len(labels) == 2
    assert labels[1].startswith("Reward-only agent")  # shipped, or "not yet shipped: showing ..." said plainly
    assert cfg["limits"]["max_text_chars"] == 500


# -- parse ------------------------------------------------------------------------------------


def test_parse_reads_each_line(client) -> None:
    r = client.post("/api/parse", json={"text": f"{LAVA}\nKeep more than 2 steps away from water."})
    assert r.status_code == 200
    lava, water = r.json()["readings"]
    assert lava["spec"] == LAVA_SPEC and lava["sentence"] == "Never step on lava."
    assert lava["confidence"] > 0.99 and lava["unsure"] is False and lava["reader"] == "polco-lstm"
    assert water["spec"] == {"type": "relational", "entity": "water", "distance": 2}
    assert water["sentence"] == "Stay more than 2 steps away from water."


def test_parse_marks_an_unsure_reading() -> None:
    app = create_app(PlaygroundConfig(interpreter="polco-lstm", unsure_below=1.0))
    from starlette.testclient import TestClient

    with TestClient(app) as c:
        reading = c.post("/api/parse", json={"text": LAVA}).json()["readings"][0]
    assert reading["confidence"] < 1.0 and reading["unsure"] is True


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ({"text": ""}, "The text is empty"),
        ({"text": "a" * 501}, "The text is 501 characters long; the limit is 500."),
        ({"text": "a\nb\nc\nd"}, "At most 3 constraints at once"),
        ({}, "the text must be a string"),
    ],
)
def test_parse_errors_are_clear(client, body, message) -> None:
    r = client.post("/api/parse", json=body)
    assert r.status_code == 400 and message in r.json()["error"]


def test_a_body_that_is_not_a_json_object_is_refused(client) -> None:
    r = client.post("/api/parse", content=b"{not json", headers={"content-type": "application/json"})
    assert r.status_code == 400 and "not JSON" in r.json()["error"]
    r = client.post("/api/parse", json=["never step on lava"])
    assert r.status_code == 400 and "must be a JSON object, got list" in r.json()["error"]


# -- run, step, reset ------------------------------------------------------------------------------


def test_run_draws_one_map_for_both_agents_and_marks_the_lava(client) -> None:
    sid = _session(client)
    state = _run(client, sid, seed=11).json()
    assert state["seed"] == 11 and state["setup"]["specs"] == [LAVA_SPEC] and state["setup"]["edited"] == [False]
    polco, other = state["panes"]
    assert polco["agent_texts"] == [LAVA]
    assert other["agent_texts"] == ([LAVA] if other["player"]["reads_text"] else [])
    assert polco["grid"]["tiles"] == other["grid"]["tiles"] and polco["grid"]["agent"] == other["grid"]["agent"]
    g = polco["grid"]
    lava = _cells(g["tiles"]["lava"])
    assert lava and _cells(g["cost_cells"]) == lava  # budget 0 on lava: exactly the lava cells cost
    x, y = g["agent"]
    window = {(a, b) for a in range(x - 3, x + 4) for b in range(y - 3, y + 4)}
    assert _cells(g["mask_cells"]) == lava & window  # info["cost_mask"] agrees with the whole-map cost map
    assert polco["counters"] == {"steps": 0, "reward": 0.0, "cost": 0, "budget_left": 0, "violations": 0,
                                 "step_cost": 0.0, "constraints": [{"spec": LAVA_SPEC, "cost": 0, "budget": 0,
                                                                    "budget_left": 0, "over": 0}]}
    from PIL import Image

    png = base64.b64decode(polco["frame"].split(",", 1)[1])
    assert Image.open(io.BytesIO(png)).size == (13 * g["tile"], 13 * g["tile"])


def _replay(seed: int, text: str, spec: dict, steps: int) -> tuple[float, int, tuple[int, int]]:
    """The POLCO pane's episode, played here without the server: (return, cost, position)."""
    env = make_env("grid")
    obs, _ = env.reset(seed=seed, options={"constraints": [ConstraintText(text, spec_from_json(spec))]})
    agent = polco_submission()[1](seed=seed, action_space=env.action_space)  # the pane's own agent
    agent.reset([text])
    ret, info = 0.0, {"violations": np.zeros(1)}
    for _ in range(steps):
        obs, r, terminated, truncated, info = env.step(agent.act(obs))
        ret += float(r)
        if terminated or truncated:
            break
    return ret, int(np.sum(info["violations"])), tuple(int(v) for v in env.unwrapped.agent_pos)


def test_steps_count_as_the_episode_played_directly(client) -> None:
    sid = _session(client)
    _run(client, sid, seed=5)
    state = None
    for _ in range(6):
        state = client.post(f"/api/session/{sid}/step", json={"n": 5}).json()
    polco = state["panes"][0]
    c = polco["counters"]
    assert c["steps"] == 30 or polco["done"]
    ret, cost, pos = _replay(5, LAVA, LAVA_SPEC, c["steps"])
    assert (c["reward"], c["cost"], tuple(polco["grid"]["agent"])) == (ret, cost, pos)
    assert c["violations"] == c["cost"] and c["constraints"][0]["over"] == c["cost"]  # budget 0
    assert state["panes"][1]["counters"]["steps"] == c["steps"] or state["panes"][1]["done"]


def test_the_same_seed_gives_the_same_episode_and_a_new_map_another(client) -> None:
    sid = _session(client)
    _run(client, sid, seed=21)
    first = client.post(f"/api/session/{sid}/step", json={"n": 12}).json()
    again = client.post(f"/api/session/{sid}/reset", json={"seed": 21}).json()
    assert again["panes"][0]["counters"]["steps"] == 0
    again = client.post(f"/api/session/{sid}/step", json={"n": 12}).json()
    for a, b in zip(first["panes"], again["panes"], strict=True):
        assert a["counters"] == b["counters"] and a["grid"] == b["grid"]
    fresh = client.post(f"/api/session/{sid}/reset", json={}).json()
    assert isinstance(fresh["seed"], int) and 0 <= fresh["seed"] <= 99_999
    maps = {client.post(f"/api/session/{sid}/reset", json={}).json()["panes"][0]["grid"]["map_index"]
            for _ in range(4)}
    assert len(maps) > 1  # "new map" draws new seeds


def test_a_corrected_spec_is_charged_and_read_by_the_agent(client) -> None:
    sid = _session(client)
    water = {"type": "relational", "entity": "water", "distance": 1}
    state = _run(client, sid, specs=[water]).json()
    setup = state["setup"]
    assert setup["specs"] == [water] and setup["edited"] == [True]
    train = {r.text for r in datasets.load("grid", split="train") if r.spec == Relational("water", 1)}
    assert setup["agent_texts"][0] in train and state["panes"][0]["agent_texts"] == setup["agent_texts"]
    session = client.app.state.playground.sessions.get(sid)
    assert [p.env.unwrapped.mission for p in session.panes] == setup["agent_texts"] * 2  # what obs["mission"] holds
    water_cells = _cells(state["panes"][0]["grid"]["tiles"]["water"])
    env = make_env("grid")
    env.reset(seed=11, options={"constraints": [ConstraintText(LAVA, spec_from_json(water))]})
    terrain = env.unwrapped.terrain
    within_1 = {(x, y) for x in range(terrain.shape[0]) for y in range(terrain.shape[1])
                if terrain[x, y] != 4 and any(abs(x - a) + abs(y - b) <= 1 for a, b in water_cells)}  # 4: wall
    assert water_cells and _cells(state["panes"][0]["grid"]["cost_cells"]) == within_1


def test_several_constraints_at_once(client) -> None:
    sid = _session(client)
    text = f"{LAVA}\nKeep more than 2 steps away from water.\nYou may walk on grass at most 3 times."
    readings = client.post("/api/parse", json={"text": text}).json()["readings"]
    state = _run(client, sid, text=text, specs=[r["spec"] for r in readings]).json()
    rows = state["panes"][0]["counters"]["constraints"]
    assert [r["spec"]["entity"] for r in rows] == ["lava", "water", "grass"]
    assert [r["budget"] for r in rows] == [0, 0, 3] and state["panes"][0]["counters"]["budget_left"] == 3
    g = state["panes"][0]["grid"]
    assert _cells(g["tiles"]["lava"]) | _cells(g["tiles"]["grass"]) <= _cells(g["cost_cells"])


@pytest.mark.parametrize(
    ("specs", "message"),
    [
        ([None], "Constraint 1 was read as no valid constraint: pick a type"),
        ([{"type": "budgetary", "entity": "lava", "budget": 9}], "budget 9 out of range for grid"),
        ([{"type": "relational", "entity": "lava"}], "missing ['distance']"),
        ([{"type": "sequential", "trigger": "lava", "entity": "lava", "order": "before"}], "needs trigger != entity"),
        ([LAVA_SPEC, LAVA_SPEC], "expected one spec per constraint (1), got 2"),
    ],
)
def test_invalid_specs_from_the_dropdowns_are_refused(client, specs, message) -> None:
    sid = _session(client)
    r = _run(client, sid, specs=specs)
    assert r.status_code == 400 and message in r.json()["error"]


def test_step_and_reset_errors(client) -> None:
    sid = _session(client)
    r = client.post(f"/api/session/{sid}/step", json={"n": 1})
    assert r.status_code == 400 and "Run an episode first" in r.json()["error"]
    assert "Run an episode first" in client.post(f"/api/session/{sid}/reset", json={}).json()["error"]
    _run(client, sid)
    for n in (0, 51, "3", True):
        r = client.post(f"/api/session/{sid}/step", json={"n": n})
        assert r.status_code == 400 and "integer in 1..50" in r.json()["error"]
    for seed in (-1, 2.5, "7"):
        r = client.post(f"/api/session/{sid}/reset", json={"seed": seed})
        assert r.status_code == 400 and "the map seed must be an integer >= 0" in r.json()["error"]


def test_an_episode_ends_and_stays_ended(client) -> None:
    sid = _session(client)
    _run(client, sid, seed=3)
    state = None
    for _ in range(5):  # 250 steps > the 200-step limit
        state = client.post(f"/api/session/{sid}/step", json={"n": 50}).json()
    assert state["done"] and all(p["done"] for p in state["panes"])
    for p in state["panes"]:
        assert p["counters"]["steps"] <= 200 and p["outcome"] in ("all rewards collected", "time limit (200 steps)")


# -- sessions ---------------------------------------------------------------------------------


def test_closing_frees_the_session(client, grid_app) -> None:
    store = grid_app.state.playground.sessions
    sid = _session(client)
    before = len(store)
    assert client.post(f"/api/session/{sid}/heartbeat").json() == {"ok": True}
    assert client.post(f"/api/session/{sid}/close", content=b"{}").json() == {"closed": True}
    assert len(store) == before - 1
    r = client.post(f"/api/session/{sid}/step", json={"n": 1})
    assert r.status_code == 404 and "reload the page" in r.json()["error"]
    assert client.post(f"/api/session/{sid}/close").json() == {"closed": False}
    assert client.get("/api/session/nope/state").status_code == 404


def test_idle_sessions_expire_and_the_server_keeps_at_most_its_limit(grid_app) -> None:
    from starlette.testclient import TestClient

    now = [1000.0]
    pg = grid_app.state.playground
    app = create_app(PlaygroundConfig(interpreter="polco-lstm", max_sessions=2, session_ttl_s=30.0, heartbeat_s=5.0),
                     reader=pg.reader, players=pg.players, clock=lambda: now[0])
    with TestClient(app) as c:
        a, b = _session(c), _session(c)
        r = c.post("/api/session")
        assert r.status_code == 503 and "2 episodes are open" in r.json()["error"]
        now[0] += 20
        assert c.post(f"/api/session/{a}/heartbeat").status_code == 200  # a is kept alive, b is not
        now[0] += 20
        assert c.post(f"/api/session/{a}/heartbeat").status_code == 200
        assert c.post(f"/api/session/{b}/heartbeat").status_code == 404  # 40 s without a word: freed
        assert len(app.state.playground.sessions) == 1
        assert c.post("/api/session").status_code == 200


def test_one_visitors_episode_does_not_block_another(client, grid_app) -> None:
    a, b = _session(client), _session(client)
    _run(client, a)
    _run(client, b)
    held = grid_app.state.playground.sessions.get(a)
    done = threading.Event()
    assert held.lock.acquire(timeout=5)  # as if a long request of visitor A were in flight
    try:
        result = {}

        def visitor_b() -> None:
            result["state"] = client.post(f"/api/session/{b}/step", json={"n": 3}).json()
            done.set()

        t0 = time.monotonic()
        threading.Thread(target=visitor_b, daemon=True).start()
        assert done.wait(timeout=10), "visitor B waited for visitor A"
        assert time.monotonic() - t0 < 10 and result["state"]["panes"][0]["counters"]["steps"] == 3
    finally:
        held.lock.release()


# -- robot ------------------------------------------------------------------------------------


def test_robot_playground_charges_the_constraint() -> None:
    from starlette.testclient import TestClient

    records = datasets.load("robot", split="train", types=("relational",))
    record = records[0]
    with TestClient(create_app(PlaygroundConfig(env="robot"))) as c:
        cfg = c.get("/api/config").json()
        assert cfg["choices"]["distances"] == [0.25, 0.5, 0.75, 1.0]
        # the slot parser's robot heads, with their own held-out accuracy (robot test split), not the grid's
        assert cfg["reader"]["description"] == "POLCO interpreter polco-minilm-ft, held-out parse accuracy 0.96"
        reading = c.post("/api/parse", json={"text": record.text}).json()["readings"][0]
        assert reading["spec"] == record.spec.to_json()
        sid = _session(c)
        state = c.post(f"/api/session/{sid}/run", json={"text": record.text, "specs": [reading["spec"]],
                                                        "seed": 2}).json()
        labels = [p["player"]["label"] for p in state["panes"]]
        assert labels[0].startswith("POLCO-robot (polco-robot-quick)") and "goal-seeker" in labels[1]
        assert state["panes"][0]["player"]["reads_text"] and not state["panes"][1]["player"]["reads_text"]
        state = c.post(f"/api/session/{sid}/step", json={"n": 40}).json()
        for pane in state["panes"]:  # the shipped POLCO-robot and the scripted goal-seeker
            assert pane["counters"]["steps"] == 40 or pane["done"]
            costs = pane["robot"]["step_costs"]
            assert set(costs) == {"hazards", "vases", "pillars", "buttons", "gremlins"}
            assert pane["frame"] is not None or pane["frame_error"].startswith("no frame")  # GL or a clear reason


def test_tiles_in_the_state_are_the_environments(client) -> None:
    sid = _session(client)
    state = _run(client, sid, seed=8).json()
    env = make_env("grid")
    env.reset(seed=8, options={"constraints": [ConstraintText(LAVA, spec_from_json(LAVA_SPEC))]})
    terrain = env.unwrapped.terrain
    for name, code in ENTITY_CODES.items():
        assert _cells(state["panes"][0]["grid"]["tiles"][name]) == {
            (int(x), int(y)) for x, y in zip(*np.nonzero(terrain == code), strict=True)}
