"""Ship motion benchmarks: one 6-DOF deck-motion sample, a grid block as the
sea_state node evaluates it (idle, and with every core busy as in a running graph), and
the sea_state node's publishing throughput against what a 1 kHz lockstep simulator
needs (2 samples per step)."""

import os
import subprocess
import sys
import time

import numpy as np

from ship_motion_pkg.deck_motion import DeckMotionModel
from ship_motion_pkg.grid_sampling import BLOCK, GridSampler
from ship_motion_pkg.imu_model import ImuModel
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
from shipsim_common.parameter_spec import resolve
from bench._timing import best_per_call


def _sample_rows(label, direction_count, target_us):
    model = DeckMotionModel.from_parameters(
        {
            "sea_state": 5,
            "component_count": 200,
            "direction_count": direction_count,
            "wave_heading": 2.5,
            "ship_speed": 5.0,
            "mount_offset": [10.0, 2.0, 5.0],
        }
    )
    harmonics = model.harmonics
    sum_s = best_per_call(lambda i: harmonics.evaluate_one(0.01 * i), 2000)
    deck_s = best_per_call(lambda i: model.sample_at(0.01 * i), 2000)
    batch = np.arange(0.0, 10.0, 0.001)
    batch_s = best_per_call(lambda i: model.evaluate(batch), 1) / batch.size
    components = harmonics.frequencies.size
    return [
        {
            "name": f"6-DOF sample, {label} ({components} components)",
            "value": sum_s * 1e6,
            "unit": "us",
            "target": f"<= {target_us} us",
            "note": "ship DOFs + rates + accelerations at one time (HarmonicSum)",
        },
        {
            "name": f"deck sample at the mount, {label}",
            "value": deck_s * 1e6,
            "unit": "us",
            "target": "",
            "note": "adds lever arm and omega, alpha from rpy; numpy scalar overhead dominates",
        },
        {
            "name": f"deck sample in a batch of 10000, {label}",
            "value": batch_s * 1e6,
            "unit": "us",
            "target": "",
            "note": "DeckMotionModel.evaluate per sample, as the node publishes",
        },
    ]


def _block_span(k):
    return k * BLOCK, (k + 1) * BLOCK - 1


def _busy_cores(count):
    """`count` processes spinning on the CPU, as the graph's nodes and a test run keep the cores busy."""
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(count)]


def _grid_block_rows():
    params = resolve(
        SEA_STATE_PARAMETERS,
        {"sea_state": 5, "component_count": 200, "wave_heading": 2.5, "imu_accel_noise": 0.01},
    )
    sampler = GridSampler(
        DeckMotionModel.from_parameters(params), ImuModel.from_parameters(params), 5_000_000
    )
    index = iter(range(10**9))  # a block is evaluated once: each call takes the next one
    cores = os.cpu_count()
    rows = []
    for load in ("idle machine", f"{cores} other processes busy"):
        busy = _busy_cores(cores) if load != "idle machine" else []
        try:
            block_s = best_per_call(lambda i: sampler.blocks(*_block_span(next(index))), 20)
        finally:
            for process in busy:
                process.kill()
                process.wait()
        rows.append(
            {
                "name": f"grid block of {BLOCK} samples, {load}",
                "value": block_s / BLOCK * 1e6,
                "unit": "us/sample",
                "target": "",
                "note": "GridSampler (one BLAS thread): 200 long-crested components, 6 DOF + rates + "
                "accelerations, IMU, fields",
            }
        )
    return rows


def _node_throughput():
    import rclpy
    from ship_motion_pkg.sea_state_node import SeaStateNode

    rate = 2000.0  # samples per second of sim time for a 1 kHz RK4 simulator
    context_args = [
        "--ros-args",
        "-p",
        f"publish_rate:={rate}",
        "-p",
        "lookahead:=0.5",
        "-p",
        "sea_state:=5",
        "-p",
        "imu_accel_noise:=0.01",
    ]
    rclpy.init(args=context_args)
    try:
        node = SeaStateNode()
        listener = rclpy.create_node("bench_listener")
        from nav_msgs.msg import Odometry
        from shipsim_common import qos

        listener.create_subscription(Odometry, "/ship/odom", lambda m: None, qos.SHIP_MOTION)
        published = node.next_index
        started = time.perf_counter()
        node.publish_until(int(5.0 * 1e9))
        elapsed = time.perf_counter() - started
        samples = node.next_index - published
        listener.destroy_node()
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
    return {
        "name": "sea_state publishing throughput",
        "value": samples / elapsed,
        "unit": "samples/s",
        "target": f">= {rate:g} samples/s",
        "note": "odom+accel+imu+wave per sample; 1 kHz sim at 1x real time needs 2000/s",
    }


def run():
    rows = _sample_rows("long-crested", 1, 20) + _sample_rows("short-crested 24 directions", 24, 300)
    rows += _grid_block_rows()
    rows.append(_node_throughput())
    return rows


if __name__ == "__main__":
    for row in run():
        print(row)
