"""A run recorded as MCAP (`bwi run --mcap`), read back with the independent `mcap` reader and decoded
with the schemas it carries: every channel's schema, every frame id placed by the tf tree, log times on
the wall clock; message counts that match the run's own trace; the scene and the grid's colours; the
same seed giving the same messages and, with --start-time, the same file; and read back for
`bwi view --replay`, the same records as the trace."""

import json
import time
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from app.cli import main
from app.run.mcap_log import start_time_ns
from app.run.trace import Trace
from app.view.replay import read_recording
from world.loader import load_building

EXPECTED = {"/map/1": "foxglove.Grid", "/map/2": "foxglove.Grid", "/tf": "foxglove.FrameTransforms",
            "/tf_static": "foxglove.FrameTransforms", "/bwibot/pose": "foxglove.PoseInFrame",
            "/bwibot/scan": "foxglove.LaserScan", "/scene": "foxglove.SceneUpdate",
            "/events": "foxglove.Log", "/tree": "foxglove.Log"}
TF_TREE = {("map", "odom"), ("odom", "base_link"), ("base_link", "base_laser"), ("base_link", "camera_link"),
           ("camera_link", "camera_optical")}  # REP 105's, as the ROS side publishes it


def read_all(path):
    """(summary, {topic: [(log_time, decoded)]}) with the mcap reader and the schemas in the file."""
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        decoded = {}
        for _, channel, message, value in reader.iter_decoded_messages(topics=list(EXPECTED)):
            decoded.setdefault(channel.topic, []).append((message.log_time, value))
    return summary, decoded


def frames_used(decoded):
    """Every frame id a message is in (the grids, poses, scans and scene entities)."""
    used = {m.frame_id for topic in ("/map/1", "/map/2", "/bwibot/pose", "/bwibot/scan") for _, m in decoded[topic]}
    return used | {e.frame_id for _, update in decoded["/scene"] for e in update.entities}


def test_a_delivery_recorded_as_mcap_reads_back_as_the_run_happened(tmp_path, capsys):
    mcap_file, trace_file = tmp_path / "run.mcap", tmp_path / "run.jsonl"
    before = time.time_ns()
    assert main(["run", "delivery", "--set", "person=carol", "--mcap", str(mcap_file), "--trace", str(trace_file),
                 "--quiet"]) == 0  # to carol, upstairs: the elevator, and the second floor
    after = time.time_ns()
    trace = Trace.load(trace_file)
    ticks = trace.last_tick
    summary, decoded = read_all(mcap_file)
    channels = {c.topic: (summary.schemas[c.schema_id].name, c.message_encoding) for c in summary.channels.values()}
    counts = {summary.channels[i].topic: n for i, n in summary.statistics.channel_message_counts.items()}
    assert channels == {**{topic: (schema, "protobuf") for topic, schema in EXPECTED.items()},
                        "/trace": ("bwi.TraceRecord", "json")}
    assert counts["/trace"] == ticks + 1  # the trace's records, record 0 too
    assert counts["/map/1"] == counts["/map/2"] == counts["/tf_static"] == 1
    assert counts["/bwibot/pose"] == counts["/tf"] == ticks  # one a tick
    assert 0 < counts["/bwibot/scan"] <= ticks
    events = sum(len(record.get("events", [])) for record in trace.records[1:])
    assert counts["/events"] == events  # everything after the start, as the trace has it
    # log times: the run's start on the wall clock, plus the mission's time; messages keep the mission's
    start = summary.statistics.message_start_time
    assert before <= start <= after
    assert summary.statistics.message_end_time - start == round(trace.records[-1]["time"] * 1e9)
    last_time, last_pose = decoded["/bwibot/pose"][-1]
    assert last_pose.timestamp.seconds * 10**9 + last_pose.timestamp.nanos == last_time - start

    edges = {(t.parent_frame_id, t.child_frame_id) for topic in ("/tf", "/tf_static")
             for _, m in decoded[topic] for t in m.transforms}
    assert edges == TF_TREE
    assert frames_used(decoded) <= {child for _, child in edges} | {"map"}
    assert {m.frame_id for _, m in decoded["/bwibot/scan"]} == {"base_laser"}

    grid = load_building("default").floors["1"].grid
    floor_map = decoded["/map/1"][0][1]
    fields = {f.name: f.offset for f in floor_map.fields}
    assert set(fields) == {"occupancy", "red", "green", "blue", "alpha"}  # Foxglove draws the colours given
    cell = floor_map.cell_stride
    assert (floor_map.column_count, len(floor_map.data)) == (grid.cols, grid.cols * grid.rows * cell)
    assert decoded["/map/2"][0][1].pose.position.z == 5.0  # the second floor above the first
    greys = {}
    for value, grey, alpha in zip(floor_map.data[fields["occupancy"]::cell], floor_map.data[fields["red"]::cell],
                                  floor_map.data[fields["alpha"]::cell]):
        greys[value] = (grey, alpha)
    assert greys[0][0] > greys[255][0] > greys[100][0]  # free lighter than unknown, unknown lighter than walls
    assert greys[255][1] < 255 == greys[0][1] == greys[100][1]  # unknown half seen through

    entities = {}
    for _, update in decoded["/scene"]:
        for entity in update.entities:
            entities.setdefault(entity.id, []).append(entity)
    assert entities["footprint/bwibot"][0].frame_locked and entities["footprint/bwibot"][0].frame_id == "base_link"
    doors = load_building("default").doors
    assert {i for i in entities if i.startswith("door/")} == {f"door/{d}" for d in doors}
    assert {i for i in entities if i.startswith("person/")} >= {"person/alice", "person/carol"}
    assert "path/bwibot" in entities and "goal/bwibot" in entities
    assert {i for i in entities if i.startswith("elevator/")} == {"elevator/elev_east/1", "elevator/elev_east/2"}

    scan = decoded["/bwibot/scan"][-1][1]
    assert len(scan.ranges) == 360
    last = last_pose.pose.position
    end = trace.records[-1]
    assert last.x > 0 and last.y > 0 and end["time"] > 40
    tree_lines = [m.message for _, m in decoded["/tree"]]
    assert tree_lines[0] == "deliver: RUNNING" and tree_lines[-1].endswith(": SUCCESS")
    asked = [json.loads(m.message) for _, m in decoded["/events"] if m.name == "hal"]
    assert any(e.get("command") == "ask_voice" for e in asked)  # the question to carol is in the log
    cabs = [e for _, u in decoded["/scene"] for e in u.entities if e.id == "elevator/elev_east/2"]
    assert [kv.value for kv in cabs[0].metadata] == ["shaft"] and ["cab"] in [[kv.value for kv in e.metadata]
                                                                              for e in cabs]  # the cab came up
    upstairs = [m.translation.z for _, t in decoded["/tf"] for m in t.transforms if m.parent_frame_id == "map"]
    assert upstairs[0] == 0.0 and upstairs[-1] == 5.0  # map -> odom lifts the robot to the second floor

    replayed = read_recording(mcap_file)
    assert replayed.records == trace.records and not replayed.problems
    scans = [t for t in replayed.scans if "bwibot" in replayed.scans[t]]
    assert len(scans) == counts["/bwibot/scan"] and replayed.scene.floors["1"]["cols"] == grid.cols
    assert {p["floor"] for t in replayed.scans.values() for p in t.values()} == {"1", "2"}
    data = mcap_file.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])  # a run killed half way: no summary, the last chunk cut
    part = read_recording(cut)
    assert 50 < len(part.records) < len(replayed.records) and part.records == replayed.records[:len(part.records)]
    (problem,) = part.problems
    assert str(problem).startswith(f"{cut}:") and "cut short" in problem.message
    assert f"read up to tick {part.records[-1]['tick']}" in problem.message


def test_the_same_seed_and_start_time_give_the_same_file_and_another_start_only_moves_the_log_times(tmp_path):
    jam = ["--fault", "door_jam@2:d1_lab"]  # the lab's door jams while the robot drives its square in the lab
    first, second, third = (tmp_path / f"{n}.mcap" for n in ("first", "second", "third"))
    for path in (first, second):
        assert main(["run", "square", "--mcap", str(path), "--start-time", "2026-12-24T10:00:00Z", "--quiet",
                     *jam]) == 0
    assert first.read_bytes() == second.read_bytes()
    assert main(["run", "square", "--mcap", str(third), "--quiet", *jam]) == 0
    base = start_time_ns("2026-12-24T10:00:00Z")
    with open(first, "rb") as f, open(third, "rb") as g:
        ours, theirs = list(make_reader(f).iter_messages()), list(make_reader(g).iter_messages())
    assert len(ours) == len(theirs) > 400
    shift = theirs[0][2].log_time - ours[0][2].log_time
    assert ours[0][2].log_time == base and shift > 0
    assert all(c1.topic == c2.topic and m1.data == m2.data and m2.log_time - m1.log_time == shift
               for (_, c1, m1), (_, c2, m2) in zip(ours, theirs))
    _, decoded = read_all(first)
    states = [e for _, u in decoded["/scene"] for e in u.entities if e.id == "door/d1_lab"]
    assert [kv.value for kv in states[-1].metadata] == ["jammed"]
    assert states[-1].cubes[0].color.r > 0.8 > states[0].cubes[0].color.r  # red once jammed, green before


def test_a_start_time_that_is_not_one_is_refused_before_anything_moves(capsys, tmp_path):
    assert main(["run", "square", "--mcap", str(tmp_path / "x.mcap"), "--start-time", "yesterday"]) == 2
    assert "invalid --start-time 'yesterday'" in capsys.readouterr().err
    assert main(["run", "square", "--start-time", "2026-12-24T10:00:00Z"]) == 2
    assert "--start-time is for --mcap or --foxglove" in capsys.readouterr().err
    assert not (tmp_path / "x.mcap").exists()


def test_the_foxglove_layout_opens_the_map_scan_scene_and_tree_log(tmp_path, capsys):
    layout = tmp_path / "layout.json"
    assert main(["view", "--foxglove-layout", str(layout)]) == 0
    written = json.loads(layout.read_text())
    scene, logs = written["content"]["items"][0]["content"], written["content"]["items"][1]["content"]["items"]
    assert scene["panelType"] == "ThreeDee" and scene["config"]["fixedFrame"] == "map"
    topics = scene["config"]["topics"]
    assert set(topics) == {"/map/1", "/map/2", "/bwibot/scan", "/scene"}
    assert topics["/map/1"]["colorMode"] == "rgba-fields"
    assert [item["content"]["config"]["topicToRender"] for item in logs] == ["/tree", "/events"]
    shipped = (Path(__file__).parents[1] / "docs" / "foxglove-layout.json").read_text()
    assert layout.read_text() == shipped  # the file in docs/ is the one bwi writes


def test_a_lidar_off_the_base_centre_is_placed_by_tf_static_and_its_scan_replays_where_it_hit(tmp_path):
    """The mount comes with the scans (hal.robot_description): /tf_static says where base_laser is,
    and the replayed points, drawn from that mount, are where the live view draws them."""
    from app.run.mcap_log import McapLog
    from app.run.mission import load_mission
    from app.run.runner import Runner
    from app.view.scene import scan_points
    from hal.robot_description import Mount, RobotDescription
    from hal.sim import SimBackend, SimConfig

    mission = load_mission(Path(__file__).parents[1] / "missions" / "delivery.yaml")
    laser = Mount(0.25, 0.1, 0.3, yaw=0.3)
    backend = SimBackend(load_building("default"), [(r.name, r.start) for r in mission.robots], mission.seed,
                         lambda e: None, SimConfig(robot=RobotDescription(laser=laser)))
    runner = Runner(mission, backend=backend, trace=True)
    log = McapLog(tmp_path / "run.mcap", runner, start_ns=0)
    for _ in range(30):
        runner.tick()
        log.tick()
    robot = runner.robots[0]
    pose, scan = robot.navigator.pose(), robot.lidar.scan()
    live = scan_points(pose.x, pose.y, pose.theta, scan.angles, scan.ranges, scan.mount)
    log.close()
    backend.close()
    _, decoded = read_all(tmp_path / "run.mcap")
    placed = {t.child_frame_id: t for _, m in decoded["/tf_static"] for t in m.transforms}["base_laser"]
    assert (placed.translation.x, placed.translation.y) == (0.25, 0.1)
    recording = read_recording(tmp_path / "run.mcap")
    last = recording.scans[max(recording.scans)]["bwibot"]["points"]
    assert len(last) > 100 and np.allclose(last, live, atol=0.02)
