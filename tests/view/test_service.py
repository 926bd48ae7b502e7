"""View sessions, their playback clock, the /api/view routes and the relay's page."""

from __future__ import annotations

import contextlib
import ipaddress
import itertools
import socket
import types
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from app.arm_files import library_arms, load_arm
from app.dynamics.vocabulary import KINDS
from app.view import install
from app.view.geometry import build_glyphs
from app.view.scene import ArmScene
from app.view.service import Playback, ViewService, session_of_client
from app.web.errors import install_error_handlers


@pytest.fixture(scope="module")
def client():
    app = FastAPI()
    install_error_handlers(app)  # as create_app does: the view answers errors as the API does
    install(app, types.SimpleNamespace(view_port=0))
    with TestClient(app) as test_client:
        yield test_client


def test_playback_clock_loops_and_holds_when_paused() -> None:
    clock = Playback(playing=True, t=0.5, rate=2.0, wall=100.0)
    assert clock.time(0.0, 2.0, now=100.25) == pytest.approx(1.0)
    assert clock.time(0.0, 2.0, now=101.0) == pytest.approx(0.5)  # 0.5 + 2 s, wrapped
    paused = Playback(playing=False, t=3.0)
    assert paused.time(0.0, 2.0) == 2.0


def test_session_id_is_read_from_the_websocket_query() -> None:
    connection = types.SimpleNamespace(request=types.SimpleNamespace(path="/?session=abc123"))
    server = types.SimpleNamespace(
        _websock_server=types.SimpleNamespace(_live_connections={7: connection}))
    assert session_of_client(server, types.SimpleNamespace(client_id=7)) == "abc123"
    connection.request.path = "/"
    assert session_of_client(server, types.SimpleNamespace(client_id=7)) is None


def test_sessions_get_their_own_arm_and_clock() -> None:
    service = ViewService()  # not started: sessions and clocks need no viser server
    a, b = service.create_session(), service.create_session()
    assert a.id != b.id
    arm = load_arm("stanford")
    t = np.linspace(0, 1, 11)
    service.set_motion(a.id, arm, t, np.tile(arm.poses["home"], (11, 1)))
    service.set_playback(a.id, t=0.7)
    assert service.get(a.id).state()["index"] == 7
    assert service.get(b.id).glyphs is None and service.get(b.id).state()["t"] == 0.0
    assert service.delete(b.id) and service.get(b.id) is None


def test_long_motions_are_drawn_at_evenly_spaced_samples() -> None:
    from app.view.service import MAX_VIEW_SAMPLES

    service = ViewService()
    session = service.create_session()
    arm = load_arm("stanford")
    count = 3 * MAX_VIEW_SAMPLES + 7
    t = np.linspace(0, 10, count)
    q = np.tile(arm.poses["home"], (count, 1))
    q[:, 0] = t / 10
    forces = [{"joint": 1, "by_kind": {"gravity": t.tolist()}}]
    glyphs = service.set_motion(session.id, arm, t, q, forces).glyphs
    assert glyphs.count == MAX_VIEW_SAMPLES
    assert glyphs.t[0] == 0 and glyphs.t[-1] == 10
    # the kept samples keep their own pose and term values
    np.testing.assert_allclose(glyphs.magnitudes[:, 0, KINDS.index("gravity")], glyphs.t)


def test_api_sessions_motion_and_playback(client: TestClient) -> None:
    created = client.post("/api/view/sessions", json={})
    assert created.status_code == 201
    sid = created.json()["id"]
    assert created.json()["websocket_path"] == f"/viser/ws/{sid}"
    home = client.put(f"/api/view/sessions/{sid}", json={"arm": "stanford"})
    assert home.status_code == 200 and home.json()["samples"] == 1
    assert home.json()["title"] == "Stanford arm"
    t = np.linspace(0, 2, 21).tolist()
    q = np.tile([0, 0, 0.5, 0, 0, 0], (21, 1)).tolist()
    forces = [{"joint": 1, "by_kind": {"gravity": np.linspace(0, 1, 21).tolist()}}]
    moved = client.put(f"/api/view/sessions/{sid}", json={"arm": "stanford", "t": t, "q": q,
                                                          "forces": forces})
    assert moved.status_code == 200 and moved.json()["end"] == 2.0
    seek = client.post(f"/api/view/sessions/{sid}/playback", json={"t": 1.0})
    assert seek.json()["index"] == 10 and seek.json()["playing"] is False
    play = client.post(f"/api/view/sessions/{sid}/playback", json={"playing": True, "rate": 2})
    assert play.json()["playing"] is True and play.json()["rate"] == 2


def test_api_rejects_bad_input_naming_the_field(client: TestClient) -> None:
    sid = client.post("/api/view/sessions", json={}).json()["id"]
    url = f"/api/view/sessions/{sid}"
    bad_arm = client.put(url, json={"arm": "nosucharm"})
    assert bad_arm.status_code == 422 and bad_arm.json()["detail"][0]["loc"] == ["body", "arm"]
    assert all(name in bad_arm.json()["detail"][0]["msg"] for name in library_arms())
    arm = load_arm("stanford").model_dump(mode="json")
    arm["joints"][1]["mass"] = -1
    invalid = client.put(url, json={"arm": arm})
    assert invalid.status_code == 422
    assert invalid.json()["detail"][0]["loc"] == ["body", "arm", "joints", 1, "mass"]
    short = client.put(url, json={"arm": "stanford", "t": [0, 1], "q": [[0, 0, 0.5]] * 2})
    assert short.status_code == 422 and short.json()["detail"][0]["loc"] == ["body", "q"]
    backwards = client.put(url, json={"arm": "stanford", "t": [1, 0],
                                      "q": [[0, 0, 0.5, 0, 0, 0]] * 2})
    assert backwards.status_code == 422 and backwards.json()["detail"][0]["loc"] == ["body", "t"]
    series = client.put(url, json={"arm": "stanford", "t": [0, 1], "q": [[0, 0, 0.5, 0, 0, 0]] * 2,
                                   "forces": [{"joint": 1, "by_kind": {"gravity": [1, 2, 3]}}]})
    assert series.status_code == 422
    assert client.put("/api/view/sessions/nope", json={"arm": "stanford"}).status_code == 404
    assert client.post("/api/view/sessions/nope/playback", json={}).status_code == 404
    assert client.post(f"{url}/playback", json={"rate": -1}).status_code == 422


def test_bars_use_the_vocabulary_colours_and_viser_panel_stays_empty() -> None:
    """The bars' colours are the vocabulary's (the page's legend: GET /api/vocabulary); the
    scene puts nothing in viser's panel (the page has the title, time and legend)."""
    from app.dynamics.vocabulary import KIND_WORDS, KINDS, hex_to_rgb, vocabulary

    arm = load_arm("scara")
    g = build_glyphs(arm, np.arange(2.0), np.zeros((2, arm.n)), np.ones((2, arm.n, len(KINDS))))
    fake = mock.MagicMock()
    fake.scene.add_batched_meshes_simple.side_effect = lambda *a, **k: mock.MagicMock()
    ArmScene(fake, g, arm.joint_types, arm.name)
    bars = next(c for c in fake.scene.add_batched_meshes_simple.call_args_list
                if c.args[0] == "/arm/bars")
    served = [hex_to_rgb(word["colour"]) for word in vocabulary()["term_kinds"]]
    assert [tuple(c) for c in bars.kwargs["batched_colors"][:len(KINDS)]] == served
    assert served == [hex_to_rgb(KIND_WORDS[kind].colour) for kind in KINDS]
    fake.gui.reset.assert_called_once()
    added = [name for name, *_ in fake.gui.method_calls if name.startswith("add_")]
    assert added == [], added


def test_viser_page_carries_the_embed_script_and_style(client: TestClient) -> None:
    """viser's page is served with the sandbox script first in its head (before viser's own
    script) and the style that hides its panel's three layouts last."""
    from app.view.relay import EMBED_SCRIPT, EMBED_STYLE

    page = client.get("/viser/").content
    head, end = page.index(b"<head>"), page.index(b"</head>")
    assert page.index(EMBED_SCRIPT) == head + len(b"<head>")
    assert page.index(EMBED_STYLE) == end - len(EMBED_STYLE)
    assert page.count(b"<script") == 2  # ours, then viser's one
    for selector in (b"[data-floating-window]", b"[data-dock-bar]", b".mantine-Paper-root"):
        assert selector in EMBED_STYLE


def test_relay_takes_the_sandboxed_frame_and_refuses_another_site(client: TestClient) -> None:
    """The page's frame is sandboxed (an opaque origin): its websocket says Origin: null and
    is relayed to its session; one from another site is refused before it is relayed."""
    from starlette.websockets import WebSocketDisconnect

    sid = client.post("/api/view/sessions", json={}).json()["id"]
    client.put(f"/api/view/sessions/{sid}", json={"arm": "planar_2r"})
    with client.websocket_connect(f"/viser/ws/{sid}", subprotocols=["viser-v1.1.1"],
                                  headers={"Origin": "null"}) as ws:
        assert ws.receive_bytes()  # viser's first messages, relayed
    with pytest.raises(WebSocketDisconnect) as closed, client.websocket_connect(
            f"/viser/ws/{sid}", subprotocols=["viser-v1.1.1"],
            headers={"Origin": "https://evil.example"}) as ws:
        ws.receive_bytes()
    assert closed.value.code == 4403


def test_viser_client_page_is_served_under_the_prefix(client: TestClient) -> None:
    page = client.get("/viser/")
    assert page.status_code == 200 and page.text.lstrip().lower().startswith("<!doctype html")
    redirect = client.get("/viser?x=1", follow_redirects=False)
    assert redirect.status_code == 307 and redirect.headers["location"] == "/viser/?x=1"


def test_relay_refuses_an_unknown_session(client: TestClient) -> None:
    from starlette.websockets import WebSocketDisconnect

    with pytest.raises(WebSocketDisconnect) as closed, \
            client.websocket_connect("/viser/ws/unknown", subprotocols=["viser-v1.1.1"]) as ws:
        ws.receive_bytes()
    assert closed.value.code == 4404


def listening_addresses(port: int) -> list[ipaddress.IPv4Address | ipaddress.IPv6Address]:
    """The local addresses of the TCP sockets listening on ``port`` (Linux /proc/net/tcp*)."""
    found = []
    for table, size in (("/proc/net/tcp", 8), ("/proc/net/tcp6", 32)):
        with contextlib.suppress(FileNotFoundError), open(table) as rows:
            for row in list(rows)[1:]:
                local, state = row.split()[1], row.split()[3]
                address, _, hex_port = local.partition(":")
                if state == "0A" and int(hex_port, 16) == port and len(address) == size:
                    # each 32-bit word is in host (little-endian) byte order
                    raw = b"".join(bytes.fromhex(address[k:k + 8])[::-1]
                                   for k in range(0, size, 8))
                    found.append(ipaddress.ip_address(raw))
    return found


def local_addresses() -> list[ipaddress.IPv4Address]:
    """This machine's own IPv4 addresses (the kernel's table of local routes)."""
    table = Path("/proc/net/fib_trie")
    lines = table.read_text().splitlines() if table.exists() else []
    return sorted({ipaddress.ip_address(previous.split()[-1])
                   for previous, line in itertools.pairwise(lines)
                   if line.strip() == "/32 host LOCAL"})


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="reads Linux's socket table")
def test_the_viser_server_listens_on_loopback_only(client: TestClient) -> None:
    """The socket itself: every listening socket on the viser port is bound to a loopback
    address, and a connection to any other address of this machine is refused."""
    service = client.app.state.view
    assert service.server is not None
    port = service.port
    bound = listening_addresses(port)
    assert bound, f"nothing listens on port {port}"
    assert all(address.is_loopback for address in bound), bound
    with socket.create_connection(("127.0.0.1", port), timeout=5):
        pass
    others = [a for a in local_addresses() if not a.is_loopback]
    for address in others:
        with pytest.raises(ConnectionRefusedError), \
                socket.create_connection((str(address), port), timeout=5):
            pass


def test_scene_show_sends_sample_k_in_one_atomic_batch() -> None:
    arm = load_arm("stanford")
    t = np.linspace(0, 1, 4)
    q = np.tile(arm.poses["home"], (4, 1)) + np.outer(t, np.ones(6)) * 0.2
    g = build_glyphs(arm, t, q, np.ones((4, 6, len(KINDS))))
    fake = mock.MagicMock()
    fake.scene.add_batched_meshes_simple.side_effect = lambda *a, **k: mock.MagicMock()
    scene = ArmScene(fake, g, arm.joint_types, arm.name)
    fake.atomic.reset_mock()
    scene.show(2)
    fake.atomic.assert_called_once()
    np.testing.assert_array_equal(scene.links.points, g.links[2])
    np.testing.assert_array_equal(scene.frames.batched_positions, g.frame_pos[2])
    np.testing.assert_array_equal(scene.bars.batched_scales, g.bar_scale[2])
    np.testing.assert_array_equal(scene.r_joints.batched_positions, g.joint_pos[2, [0, 1, 3, 4, 5]])
    np.testing.assert_array_equal(scene.p_joints.batched_positions, g.joint_pos[2, [2]])
    assert scene.shown == 2
    # R joints are cylinders, P joints boxes, each added once in this client's own scene
    names = [c.args[0] for c in fake.scene.add_batched_meshes_simple.call_args_list]
    assert names == ["/arm/joints_R", "/arm/joints_P", "/arm/bars"]


def test_scenes_are_lit_without_environment_map_or_shadows() -> None:
    """Every client gets the server scene's lighting: viser's environment map off (its PMREM
    prefiltering) and the default lights without shadows (their cascades), a hemisphere fill
    instead (both held the page's frames on software WebGL)."""
    from app.view.service import FILL_LIGHT, configure_lighting

    scene = mock.MagicMock()
    configure_lighting(scene)
    scene.configure_environment_map.assert_called_once_with(hdri=None)
    scene.configure_default_lights.assert_called_once_with(enabled=True, cast_shadow=False)
    sky, ground, intensity = FILL_LIGHT
    scene.add_light_hemisphere.assert_called_once_with(
        "/fill", sky_color=sky, ground_color=ground, intensity=intensity)
    service = ViewService()
    with mock.patch("app.view.service.configure_lighting") as configured:
        service.start()
        try:
            configured.assert_called_once_with(service.server.scene)
        finally:
            service.stop()


def test_a_ghost_arm_follows_the_second_motion_beside_the_solid_one() -> None:
    """The Control tab's view: the simulated q solid, the desired q as a translucent second arm
    of the same geometry at the same samples, moved in the same atomic batch; its nodes under
    /arm (removed with the scene) and no frames, bars or labels of its own."""
    from app.view.ghost import GHOST_OPACITY

    arm = load_arm("scara")  # R and P joints
    t = np.linspace(0, 1, 5)
    q = np.zeros((5, arm.n))
    desired = q + np.outer(t, [0.3, -0.2, 0.05, 0.4])
    service = ViewService()
    session = service.create_session()
    service.set_motion(session.id, arm, t, q, ghost_q=desired)
    assert session.state()["ghost"] is True
    solid, ghost = session.glyphs, session.ghost
    np.testing.assert_allclose(ghost.links, build_glyphs(arm, t, desired).links)
    assert np.all(solid.bounds[0] <= ghost.bounds[0]) and np.all(solid.bounds[1] >= ghost.bounds[1])
    fake = mock.MagicMock()
    fake.scene.add_batched_meshes_simple.side_effect = lambda *a, **k: mock.MagicMock()
    fake.scene.add_line_segments.side_effect = lambda *a, **k: mock.MagicMock()
    scene = ArmScene(fake, solid, arm.joint_types, arm.name, ghost=ghost)
    meshes = {c.args[0]: c for c in fake.scene.add_batched_meshes_simple.call_args_list}
    assert meshes["/arm/ghost/joints_R"].kwargs["opacity"] == GHOST_OPACITY
    assert "opacity" not in meshes["/arm/joints_R"].kwargs  # the simulated arm stays solid
    assert all(name.startswith("/arm/") for name in meshes)
    fake.atomic.reset_mock()
    scene.show(3)
    fake.atomic.assert_called_once()
    np.testing.assert_array_equal(scene.ghost.links.points, ghost.links[3])
    np.testing.assert_array_equal(scene.links.points, solid.links[3])
    assert not np.allclose(scene.ghost.links.points, scene.links.points)
    r_joints = [i for i, c in enumerate(arm.joint_types) if c == "R"]
    np.testing.assert_array_equal(scene.ghost.bodies[0][0].batched_positions,
                                  ghost.joint_pos[3, r_joints])
    # a motion sent without a ghost takes it away
    service.set_motion(session.id, arm, t, q)
    assert session.ghost is None and session.state()["ghost"] is False
    with pytest.raises(ValueError, match="ghost_q"):
        service.set_motion(session.id, arm, t, q, ghost_q=desired[:3])


def test_api_takes_a_ghost_with_the_samples_only(client: TestClient) -> None:
    sid = client.post("/api/view/sessions", json={}).json()["id"]
    url = f"/api/view/sessions/{sid}"
    t = [0.0, 1.0]
    q = [[0, 0, 0.5, 0, 0, 0]] * 2
    shown = client.put(url, json={"arm": "stanford", "t": t, "q": q,
                                  "ghost_q": [[0.1, 0, 0.5, 0, 0, 0]] * 2})
    assert shown.status_code == 200 and shown.json()["ghost"] is True
    for body in ({"arm": "stanford", "ghost_q": q},                          # no samples
                 {"arm": "stanford", "t": t, "q": q, "ghost_q": q[:1]},      # too few
                 {"arm": "stanford", "t": t, "q": q, "ghost_q": [[0, 0]] * 2}):  # too short
        answer = client.put(url, json=body)
        assert answer.status_code == 422, body
        assert answer.json()["detail"][0]["loc"] == ["body", "ghost_q"]
