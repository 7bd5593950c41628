"""run.mcap read back with the independent `mcap` reader.

Runs the `tether` binary (path from $TETHER_BIN, else target/release/tether
or target/debug/tether of this repository) on a small scenario and checks
topics, schemas, encodings, message counts against timeseries.csv and
summary.json, log times (simulated time in ns) and the Foxglove scene; and
on a scenario with a structure, the `/contacts` topic against contacts.csv
and the `structure` and `contacts` entities of the scene.
"""

from __future__ import annotations

import csv
import json
from collections import defaultdict
from pathlib import Path

import pytest
from _helpers import (
    REPO,
    SPACE_QUAD_CORNERS,
    SPACE_QUAD_NAME,
    SPACE_SCENARIO,
    run_cli,
)

mcap_reader = pytest.importorskip("mcap.reader")


SCENARIO = """
units = "si"

[simulation]
end_time = 8
output_rate = 200

[release]
altitude = 1000
velocity = [50, 0, 0]

[lead]
mass = 100
area = 0.05

[follower]
mass = 5
area = 0.05
drag_ratio = 3

[tether]
length = 100
linear_density = 0.01
diameter = 0.003
stiffness = 5e4
beads = 10

[reel]
radius = 0.05
mass = 1
"""

#: The small scenario with a rigid follower tied at its nose, spinning, so
#: that its attitude changes in every axis.
RIGID_SCENARIO = SCENARIO + """
[follower.rigid]
inertia = [0.02, 0.2, 0.2]
attachment = [0.3, 0, 0]
yaw_pitch_roll = [10, -5, 20]
angular_velocity = [3, 1, -2]
"""

SAMPLE_TOPICS = {"/lead", "/follower", "/reel", "/tension", "/beads", "/scene"}
TOPICS = SAMPLE_TOPICS | {"/events", "/log", "/tf"}
SCHEMAS = {
    "/log": "foxglove.Log",
    "/tf": "foxglove.FrameTransform",
    "/lead": "tether.Body",
    "/follower": "tether.Body",
    "/reel": "tether.Reel",
    "/tension": "tether.Tension",
    "/beads": "tether.Beads",
    "/events": "tether.Event",
    "/scene": "foxglove.SceneUpdate",
}


def read_run(out: Path):
    with open(out / "timeseries.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "run.mcap", "rb") as f:
        reader = mcap_reader.make_reader(f)
        header_summary = reader.get_summary()
        messages = [
            (schema, channel, message, json.loads(message.data))
            for schema, channel, message in reader.iter_messages(log_time_order=False)
        ]
    contacts = None
    if (out / "contacts.csv").exists():
        with open(out / "contacts.csv", newline="") as f:
            contacts = list(csv.DictReader(f))
    return {
        "rows": rows,
        "summary": summary,
        "mcap_summary": header_summary,
        "messages": messages,
        "contacts": contacts,
    }


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("mcap")
    scenario = tmp / "small.toml"
    scenario.write_text(SCENARIO)
    out = tmp / "out"
    run_cli(scenario, out)
    return read_run(out)


@pytest.fixture(scope="module")
def space_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("mcap-space")
    scenario = tmp / "edge-swing.toml"
    scenario.write_text(SPACE_SCENARIO)
    out = tmp / "out"
    run_cli(scenario, out)
    return read_run(out)


@pytest.fixture(scope="module")
def rigid_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("mcap-rigid")
    scenario = tmp / "rigid.toml"
    scenario.write_text(RIGID_SCENARIO)
    out = tmp / "out"
    run_cli(scenario, out)
    r = read_run(out)
    with open(out / "bodies.csv", newline="") as f:
        r["bodies"] = list(csv.DictReader(f))
    return r


def by_topic(run):
    out = defaultdict(list)
    for schema, channel, message, data in run["messages"]:
        out[channel.topic].append((schema, channel, message, data))
    return out


def ns(t: float) -> int:
    return round(t * 1e9)


def test_topics_schemas_and_encodings(run):
    s = run["mcap_summary"]
    topics = {c.topic for c in s.channels.values()}
    assert topics == TOPICS
    for c in s.channels.values():
        assert c.message_encoding == "json"
        schema = s.schemas[c.schema_id]
        assert schema.encoding == "jsonschema"
        assert schema.name == SCHEMAS[c.topic]
        doc = json.loads(schema.data)
        assert doc["type"] == "object"
    scene = next(c for c in s.channels.values() if c.topic == "/scene")
    scene_schema = json.loads(s.schemas[scene.schema_id].data)
    assert scene_schema["title"] == "foxglove.SceneUpdate"
    assert set(scene_schema["properties"]) >= {"deletions", "entities"}


def test_message_counts(run):
    topics = by_topic(run)
    n_rows = len(run["rows"])
    assert n_rows == 8 * 200 + 1
    for t in SAMPLE_TOPICS:
        assert len(topics[t]) == n_rows, t
    assert len(topics["/events"]) == len(run["summary"]["events"])
    assert len(topics["/log"]) == len(run["summary"]["events"])
    assert len(topics["/tf"]) == 2 * n_rows
    stats = run["mcap_summary"].statistics
    assert stats.message_count == len(run["messages"])


def test_log_times_are_simulated_ns_and_monotone(run):
    topics = by_topic(run)
    for topic, msgs in topics.items():
        last = -1
        for _, _, message, data in msgs:
            if topic == "/scene":
                ts = data["entities"][0]["timestamp"]
                t_ns = ts["sec"] * 1_000_000_000 + ts["nsec"]
            elif topic in ("/log", "/tf"):
                ts = data["timestamp"]
                t_ns = ts["sec"] * 1_000_000_000 + ts["nsec"]
            else:
                t_ns = ns(data["time_s"])
            assert message.log_time == t_ns, topic
            assert message.publish_time == message.log_time
            assert message.log_time >= last, topic
            last = message.log_time
    # The sample topics are at the csv's times.
    times = [ns(float(r["time_s"])) for r in run["rows"]]
    assert [m.log_time for _, _, m, _ in topics["/lead"]] == times


def test_sample_values_match_the_csv(run):
    topics = by_topic(run)
    for row, (_, _, _, lead), (_, _, _, reel), (_, _, _, tension), (_, _, _, beads) in zip(
        run["rows"], topics["/lead"], topics["/reel"], topics["/tension"], topics["/beads"]
    ):
        assert lead["time_s"] == float(row["time_s"])
        assert lead["position"]["x"] == float(row["lead_x_m"])
        assert lead["position"]["z"] == float(row["lead_z_m"])
        assert lead["speed"] == pytest.approx(float(row["lead_speed_m_s"]), rel=1e-15)
        assert reel["line_out_m"] == float(row["line_out_m"])
        assert reel["resistance_n"] == float(row["reel_resistance_n"])
        assert tension["max_tension_n"] == float(row["max_tension_n"])
        assert tension["tension_lead_end_n"] == tension["tension_n"][0]
        assert tension["tension_lead_end_n"] == float(row["tension_lead_end_n"])
        assert tension["tension_follower_end_n"] == float(row["tension_follower_end_n"])
        # The follower hangs on the exit element until a bead is released,
        # then on the last element.
        follower_element = -1 if beads["released"] > 0 else 0
        assert tension["tension_follower_end_n"] == tension["tension_n"][follower_element]
        assert len(tension["tension_n"]) == 11
        # Plottable: flat numbers, not strings.
        for v in (lead["speed"], reel["line_out_rate_m_s"], tension["max_tension_element"]):
            assert isinstance(v, (int, float)) and not isinstance(v, bool)


def test_events_match_the_summary(run):
    events = [d for _, _, _, d in by_topic(run)["/events"]]
    assert [(e["time_s"], e["kind"], e["detail"]) for e in events] == [
        (e["time_s"], e["kind"], e["detail"]) for e in run["summary"]["events"]
    ]
    assert "line-fully-out" in {e["kind"] for e in events}


def test_scene_draws_the_tether(run):
    topics = by_topic(run)
    lead = {m.log_time: d for _, _, m, d in topics["/lead"]}
    follower = {m.log_time: d for _, _, m, d in topics["/follower"]}
    beads = {m.log_time: d for _, _, m, d in topics["/beads"]}
    for _, _, message, scene in topics["/scene"]:
        assert scene["deletions"] == []
        (entity,) = scene["entities"]
        assert entity["frame_id"] == "world"
        assert entity["id"] == "tether"
        (line,) = entity["lines"]
        assert line["type"] == 0  # LINE_STRIP
        points = line["points"]
        lp = lead[message.log_time]["position"]
        fp = follower[message.log_time]["position"]
        assert points[0] == lp
        assert points[-1] == fp
        b = beads[message.log_time]
        released = [p for p in b["positions"] if p is not None]
        assert b["released"] == len(released)
        assert len(points) == 2 + len(released)
        # The released beads in chain order, from the lead.
        assert points[1:-1] == released
        spheres = entity["spheres"]
        assert len(spheres) == 2
        assert spheres[0]["pose"]["position"] == lp
        assert spheres[1]["pose"]["position"] == fp
    # Beads are on the reel at first (null) and all out at the end.
    first = beads[min(beads)]
    last = beads[max(beads)]
    assert all(p is None for p in first["positions"])
    assert all(p is not None for p in last["positions"])


def test_no_structure_no_contact_topic(run):
    assert run["contacts"] is None
    topics = {c.topic for c in run["mcap_summary"].channels.values()}
    assert "/contacts" not in topics


def test_space_topics_and_schemas(space_run):
    s = space_run["mcap_summary"]
    topics = {c.topic: c for c in s.channels.values()}
    assert set(topics) == TOPICS | {"/contacts"}
    for topic, c in topics.items():
        assert c.message_encoding == "json"
        schema = s.schemas[c.schema_id]
        assert schema.encoding == "jsonschema"
        assert schema.name == {**SCHEMAS, "/contacts": "tether.Contacts"}[topic]
    doc = json.loads(s.schemas[topics["/contacts"].schema_id].data)
    assert set(doc["properties"]) == {"time_s", "active", "contact_force_n", "contacts"}
    item = doc["properties"]["contacts"]["items"]
    assert set(item["required"]) == {
        "id", "quad", "quad_name", "edge", "element", "point", "force", "force_n", "sliding"
    }
    # The event schema names the contact events.
    events = json.loads(s.schemas[topics["/events"].schema_id].data)
    kinds = set(events["properties"]["kind"]["enum"])
    assert {"contact-made", "contact-released", "face-impact", "severance"} <= kinds
    # The scene schema describes the primitives the structure and contacts use.
    scene = json.loads(s.schemas[topics["/scene"].schema_id].data)
    entity = scene["properties"]["entities"]["items"]["properties"]
    for kind, fields in [
        ("triangles", {"pose", "points", "color", "colors", "indices"}),
        ("arrows", {"pose", "shaft_length", "shaft_diameter", "head_length", "head_diameter", "color"}),
        ("texts", {"pose", "billboard", "font_size", "scale_invariant", "color", "text"}),
    ]:
        assert set(entity[kind]["items"]["properties"]) == fields, kind


def test_space_contacts_topic_matches_contacts_csv(space_run):
    topics = by_topic(space_run)
    rows = space_run["rows"]
    contacts = space_run["contacts"]
    msgs = topics["/contacts"]
    # One message per sample, at the sample times.
    assert len(msgs) == len(rows)
    assert [m.log_time for _, _, m, _ in msgs] == [ns(float(r["time_s"])) for r in rows]
    # As many contacts in all as contacts.csv rows, with the same values.
    listed = [(d["time_s"], c) for _, _, _, d in msgs for c in d["contacts"]]
    assert len(listed) == len(contacts) > 0
    assert sum(int(r["active_contacts"]) for r in rows) == len(contacts)
    for (t, c), row in zip(listed, contacts):
        assert t == float(row["time_s"])
        assert c["id"] == int(row["id"])
        assert c["quad"] == int(row["quad"])
        assert c["quad_name"] == SPACE_QUAD_NAME
        assert c["edge"] == int(row["edge"])
        assert c["element"] == int(row["element"])
        assert c["point"] == {
            "x": float(row["point_x_m"]),
            "y": float(row["point_y_m"]),
            "z": float(row["point_z_m"]),
        }
        f = (float(row["force_x_n"]), float(row["force_y_n"]), float(row["force_z_n"]))
        assert c["force"] == dict(zip("xyz", f))
        assert c["force_n"] == pytest.approx(sum(x * x for x in f) ** 0.5, rel=1e-15)
        assert c["sliding"] == (row["sliding"] == "true")
    for (_, _, _, d), row in zip(msgs, rows):
        assert d["active"] == len(d["contacts"]) == int(row["active_contacts"])
        assert d["contact_force_n"] == float(row["contact_force_n"])
    # The first sample with a contact is not before the first contact-made event.
    first = space_run["summary"]["first_contact_time_s"]
    assert min(t for t, _ in listed) >= first


def test_space_scene_draws_structure_and_contacts(space_run):
    topics = by_topic(space_run)
    contacts_at = {m.log_time: d for _, _, m, d in topics["/contacts"]}
    corners = [dict(zip("xyz", c)) for c in SPACE_QUAD_CORNERS]
    seen = 0
    for _, _, message, scene in topics["/scene"]:
        entities = {e["id"]: e for e in scene["entities"]}
        assert [e["id"] for e in scene["entities"]] == ["tether", "structure", "contacts"]
        for e in scene["entities"]:
            assert e["frame_id"] == "world"
            ts = e["timestamp"]
            assert ts["sec"] * 1_000_000_000 + ts["nsec"] == message.log_time
        structure = entities["structure"]
        (outline,) = structure["lines"]
        assert outline["type"] == 1  # LINE_LOOP
        assert outline["points"] == corners
        (panel,) = structure["triangles"]
        assert len(panel["points"]) % 3 == 0
        assert all(p in corners for p in panel["points"])
        assert [t["text"] for t in structure["texts"]] == [SPACE_QUAD_NAME]
        assert {"key": "quad 0", "value": SPACE_QUAD_NAME} in structure["metadata"]
        listed = contacts_at[message.log_time]["contacts"]
        drawn = entities["contacts"]
        assert [s["pose"]["position"] for s in drawn["spheres"]] == [c["point"] for c in listed]
        assert len(drawn["arrows"]) == sum(1 for c in listed if c["force_n"] > 0)
        assert len(drawn["texts"]) == len(listed)
        seen += len(listed)
    assert seen == len(space_run["contacts"]) > 0


VENDORED = REPO / "crates" / "tether-app" / "src" / "output" / "foxglove_schemas"


@pytest.mark.parametrize("which", ["run", "space_run", "rigid_run"])
def test_every_message_validates_against_its_schema(which, request):
    """Every message of every topic is valid under the schema written in the
    file (jsonschema, the schema's own draft); the foxglove.* schemas are
    Foxglove's published files, vendored unchanged."""
    jsonschema = pytest.importorskip("jsonschema")
    r = request.getfixturevalue(which)
    s = r["mcap_summary"]
    validators = {}
    for c in s.channels.values():
        schema = json.loads(s.schemas[c.schema_id].data)
        if s.schemas[c.schema_id].name.startswith("foxglove."):
            stem = s.schemas[c.schema_id].name.split(".", 1)[1]
            assert schema == json.loads((VENDORED / f"{stem}.json").read_text()), stem
        cls = jsonschema.validators.validator_for(schema)
        cls.check_schema(schema)
        validators[c.topic] = cls(schema)
    counts = defaultdict(int)
    for _, channel, _, data in r["messages"]:
        errors = list(validators[channel.topic].iter_errors(data))
        assert not errors, (channel.topic, errors[0].message, list(errors[0].path))
        counts[channel.topic] += 1
    assert counts["/log"] > 0 and counts["/tf"] > 0 and counts["/scene"] > 0


def test_log_and_frames(run):
    topics = by_topic(run)
    events = run["summary"]["events"]
    logs = [d for _, _, _, d in topics["/log"]]
    assert [l["message"].split(" ")[0] for l in logs] == [e["kind"] for e in events]
    assert all(l["level"] == 2 and l["name"] == "tether" for l in logs)
    frames = [d for _, _, _, d in topics["/tf"]]
    assert {f["child_frame_id"] for f in frames} == {"lead", "follower"}
    assert {f["parent_frame_id"] for f in frames} == {"world"}
    lead = [f for f in frames if f["child_frame_id"] == "lead"]
    row = run["rows"][-1]
    last = lead[-1]["translation"]
    assert last["x"] == pytest.approx(float(row["lead_x_m"]))
    assert last["z"] == pytest.approx(float(row["lead_z_m"]))
    assert lead[-1]["rotation"] == {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}


def test_scene_draws_the_rigid_body_with_its_attitude(rigid_run):
    """The rigid follower is a box and a nose arrow at its centre of mass,
    oriented by the attitude of bodies.csv at the same time (read back from
    the file, bit for bit); the point-mass lead keeps its sphere; /tf
    carries the same attitude."""
    topics = by_topic(rigid_run)
    rows = {ns(float(r["time_s"])): r for r in rigid_run["bodies"] if r["body"] == "follower"}
    lead = {m.log_time: d for _, _, m, d in topics["/lead"]}
    tf = {
        m.log_time: d
        for _, _, m, d in topics["/tf"]
        if d["child_frame_id"] == "follower"
    }
    assert len(topics["/scene"]) == len(rows) > 10
    turned = 0
    for _, _, message, scene in topics["/scene"]:
        (entity,) = scene["entities"]
        row = rows[message.log_time]
        q = {k: float(row["q" + k]) for k in "xyzw"}
        centre = {k: float(row[f"cm_{k}_m"]) for k in "xyz"}
        (cube,) = entity["cubes"]
        (arrow,) = entity["arrows"]
        for shape in (cube, arrow):
            assert shape["pose"]["orientation"] == q
            assert shape["pose"]["position"] == centre
        # Long along the body x axis.
        assert cube["size"]["x"] == 3 * cube["size"]["y"] == 3 * cube["size"]["z"]
        (sphere,) = entity["spheres"]
        assert sphere["pose"]["position"] == lead[message.log_time]["position"]
        assert tf[message.log_time]["rotation"] == q
        turned += q["w"] < 0.95
    # It does turn (the attitude is not a constant).
    assert turned > 0
