"""The Foxglove layout bwi ships (`bwi view --foxglove-layout FILE` writes it; Foxglove: Layouts,
Import from file): a 3D panel with the floors' maps, the robots' scans, the scene (doors, people,
elevators, paths, goals, footprints) and the tf tree, beside the behaviour tree's log and the events'.
It opens an MCAP of a run (`bwi run --mcap`) and a live one (`bwi run --foxglove`) alike: both have
the channels of app/run/foxglove_channels.py. Built with foxglove-sdk's layout types, so that the
file is one Foxglove reads.
"""

from __future__ import annotations

from pathlib import Path

import foxglove.layouts as fl

from app.run.foxglove_encode import BASE, MAP


def layout(floors: list[str], robots: list[str]) -> fl.Layout:
    """The layout for a run on these floors with these robots (their topics are named after them)."""
    several = len(robots) > 1
    topics: dict[str, fl.BaseRendererTopicSettings] = {
        # the maps' own colours (their red, green, blue and alpha fields), drawn behind the rest
        **{f"/map/{floor}": fl.BaseRendererGridTopicSettings(visible=True, color_mode="rgba-fields",
                                                             draw_behind=True, frame_locked=True)
           for floor in floors},
        **{f"/{robot}/scan": fl.BaseRendererLaserScanTopicSettings(visible=True, point_size=4.0, color_mode="flat",
                                                                   flat_color="#ff3030") for robot in robots},
        "/scene": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
    }
    follow = f"{robots[0]}/{BASE}" if several else BASE
    scene = fl.ThreeDeePanel(title="building", config=fl.ThreeDeeConfig(
        fixed_frame=MAP, follow_tf=follow, follow_mode="follow-position", topics=topics))
    tree = fl.LogPanel(title="behaviour tree", config=fl.LogConfig(topic_to_render="/tree"))
    events = fl.LogPanel(title="events", config=fl.LogConfig(topic_to_render="/events"))
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=2, content=scene),
        fl.SplitItem(proportion=1, content=fl.SplitContainer(direction="column", items=[
            fl.SplitItem(proportion=1, content=tree), fl.SplitItem(proportion=1, content=events)]))]))


def default_layout() -> fl.Layout:
    """For the examples: the default building's floors and its one robot."""
    from world.loader import load_building

    return layout(sorted(load_building("default").floors), ["bwibot"])


def write_layout(path: str | Path, made: fl.Layout | None = None) -> None:
    Path(path).write_text((made or default_layout()).to_json() + "\n", encoding="utf-8")
