"""A run recorded as MCAP (`bwi run --mcap`), read back with the mcap reader and decoded with the
schemas it carries: the channels and schemas Foxglove expects, and message counts that match the
run's own trace; and read back for `bwi view --replay`, the same records as the trace."""

import json

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from app.cli import main
from app.run.trace import Trace
from app.view.replay import read_recording
from world.loader import load_building

EXPECTED = {"/map/1": "foxglove.Grid", "/map/2": "foxglove.Grid", "/tf": "foxglove.FrameTransforms",
            "/bwibot/pose": "foxglove.PoseInFrame", "/bwibot/scan": "foxglove.LaserScan",
            "/events": "foxglove.Log", "/tree": "foxglove.Log"}


def test_a_delivery_recorded_as_mcap_reads_back_as_the_run_happened(tmp_path, capsys):
    mcap_file, trace_file = tmp_path / "run.mcap", tmp_path / "run.jsonl"
    assert main(["run", "delivery", "--mcap", str(mcap_file), "--trace", str(trace_file), "--quiet"]) == 0
    trace = Trace.load(trace_file)
    ticks = trace.last_tick
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        channels = {c.topic: (summary.schemas[c.schema_id].name, c.message_encoding) for c in summary.channels.values()}
        counts = {summary.channels[i].topic: n for i, n in summary.statistics.channel_message_counts.items()}
        assert channels == {**{topic: (schema, "protobuf") for topic, schema in EXPECTED.items()},
                            "/trace": ("bwi.TraceRecord", "json")}
        assert counts["/trace"] == ticks + 1  # the trace's records, record 0 too
        assert counts["/map/1"] == counts["/map/2"] == 1
        assert counts["/bwibot/pose"] == counts["/tf"] == ticks  # one a tick
        assert 0 < counts["/bwibot/scan"] <= ticks
        events = sum(len(record.get("events", [])) for record in trace.records[1:])
        assert counts["/events"] == events  # everything after the start, as the trace has it
        assert summary.statistics.message_end_time == round(trace.records[-1]["time"] * 1e9)
        decoded = {}
        for _, channel, _, message in reader.iter_decoded_messages(topics=list(EXPECTED)):
            decoded.setdefault(channel.topic, []).append(message)
    grid = load_building("default").floors["1"].grid
    floor_map = decoded["/map/1"][0]
    assert (floor_map.column_count, len(floor_map.data)) == (grid.cols, grid.cols * grid.rows)
    assert floor_map.frame_id == "floor_1" and decoded["/bwibot/pose"][0].frame_id == "floor_1"
    scan = decoded["/bwibot/scan"][-1]
    assert len(scan.ranges) == 360 and scan.frame_id == "bwibot"
    last = decoded["/bwibot/pose"][-1].pose.position
    end = trace.records[-1]
    assert last.x > 0 and last.y > 0 and end["time"] > 40
    tree_lines = [m.message for m in decoded["/tree"]]
    assert tree_lines[0] == "deliver: RUNNING" and tree_lines[-1].endswith(": SUCCESS")
    asked = [json.loads(m.message) for m in decoded["/events"] if m.name == "hal"]
    assert any(e.get("command") == "ask_voice" for e in asked)  # the question to alice is in the log

    replayed = read_recording(mcap_file)
    assert replayed.records == trace.records and not replayed.problems
    scans = [t for t in replayed.scans if "bwibot" in replayed.scans[t]]
    assert len(scans) == counts["/bwibot/scan"] and replayed.scene.floors["1"]["cols"] == grid.cols
    data = mcap_file.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])  # a run killed half way: no summary, the last chunk cut
    part = read_recording(cut)
    assert 50 < len(part.records) < len(replayed.records) and part.records == replayed.records[:len(part.records)]
    (problem,) = part.problems
    assert str(problem).startswith(f"{cut}:") and "cut short" in problem.message
    assert f"read up to tick {part.records[-1]['tick']}" in problem.message
