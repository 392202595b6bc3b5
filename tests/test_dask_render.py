"""Tiles on a local Dask cluster give the single-process image, also when a worker is killed."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest
from distributed import Client, LocalCluster

from specpoly.distributed.cluster import WorkersLost
from specpoly.distributed.render_farm import render_frames
from specpoly.render import render
from specpoly.scene import CameraKey, load_scene

# Counts that do not depend on how the frame was cut into tiles.
COUNTS = (
    "pixels",
    "shading_points",
    "glint_paths",
    "caustics",
    "glints",
    "tuples_all",
    "tuples_tested",
    "tuples_solved",
    "paths_valid",
)


def on_cluster(client, scene, **settings):
    return dict(render_frames(client, scene, scene.name, **settings))


def assert_same_render(tiled, whole):
    assert np.array_equal(tiled.image, whole.image)
    for key in COUNTS:
        assert tiled.stats[key] == whole.stats[key], key


def test_tiles_put_together_equal_one_render(client):
    scene = load_scene("pool").with_resolution(40, 28)  # edge tiles are cut short
    ((frame, result),) = on_cluster(client, scene, tile_size=16).items()
    assert frame == 0 and result.image.shape == (28, 40, 3)
    whole = render(scene, "pool", threads=1)
    assert whole.stats["paths_valid"] > 0
    assert_same_render(result, whole)
    d = result.stats["distributed"]
    assert d["tiles"] == 6 and d["workers"] == 2
    # The scene reached each worker once and each built its renderer once, for all its tiles.
    assert 1 <= d["renderer_builds"] <= 2


def test_glints_land_in_the_tile_that_owns_their_pixel(client):
    scene = load_scene("glints").with_resolution(40, 40)
    result = on_cluster(client, scene, tile_size=10)[0]
    whole = render(scene, "glints", threads=1)
    assert whole.stats["glint_paths"] > 10
    assert_same_render(result, whole)


def test_frames_of_a_camera_path_spread_over_the_workers(client):
    pool = load_scene("pool").with_resolution(24, 24)
    c = pool.camera
    moved = tuple(x + d for x, d in zip(c.origin, (0.4, 0.2, 0.0)))
    scene = pool.with_camera_path([CameraKey(0, c.origin, c.target), CameraKey(2, moved, c.target)])
    results = on_cluster(client, scene, tile_size=12)
    assert sorted(results) == [0, 1, 2]
    for frame, result in results.items():
        assert_same_render(result, render(scene.at_frame(frame), "pool", threads=1))
    assert not np.array_equal(results[0].image, results[2].image)
    only = on_cluster(client, scene, frames=[1], tile_size=12)
    assert list(only) == [1] and np.array_equal(only[1].image, results[1].image)


def killer(client, killed):
    """A progress hook that SIGKILLs the process of a worker running tiles, once."""

    def kill_a_busy_worker(done, total):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
        os.kill(pid, signal.SIGKILL)
        killed.append(busy[0])

    return kill_a_busy_worker


def test_a_killed_worker_s_tiles_are_rendered_again_elsewhere(client):
    scene = load_scene("pool").with_resolution(96, 96)
    killed = []
    result = on_cluster(client, scene, tile_size=16, on_progress=killer(client, killed))[0]
    assert killed
    assert_same_render(result, render(scene, "pool", threads=1))
    assert result.stats["distributed"]["tiles"] == 36
    client.wait_for_workers(2, timeout=60)  # the nanny restarts it for the next test


def test_tiles_whose_workers_keep_dying_are_given_up_in_one_error(client):
    scheduler = client.cluster.scheduler
    allowed, scheduler.allowed_failures = scheduler.allowed_failures, 0
    try:
        with pytest.raises(WorkersLost, match="workers kept dying while rendering"):
            on_cluster(
                client,
                load_scene("pool").with_resolution(96, 96),
                tile_size=16,
                on_progress=killer(client, []),
            )
    finally:
        scheduler.allowed_failures = allowed
    client.wait_for_workers(2, timeout=60)


def test_the_scene_survives_the_death_of_the_only_worker_holding_it():
    scene = load_scene("pool").with_resolution(48, 48)
    killed = []
    with (
        LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        Client(cluster) as alone,
    ):

        def kill_the_worker(done, total):
            if not killed:
                pids = alone.run(os.getpid)
                (pid,) = pids.values()
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)

        result = on_cluster(alone, scene, tile_size=16, on_progress=kill_the_worker)[0]
    # The scene was a task result on the dead worker alone: it was computed again from the task
    # for the restarted worker, which built its renderer again.
    assert killed and result.stats["distributed"]["renderer_builds"] >= 1
    assert_same_render(result, render(scene, "pool", threads=1))
