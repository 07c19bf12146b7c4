#!/usr/bin/env python3
"""The ViCo bridge and the simulator protocol from Python.

Generates grpcio stubs for ella/sim/v1/simulator.proto, then checks the bridge's mapping of
recorded ViCo dictionaries to messages and back, its lockstep servicer over loopback gRPC with a
stand-in environment (ViCo itself cannot run here), and a real `ella-sim serve` driven from
Python.
"""
import argparse
import json
import math
import os
import struct
import subprocess
import sys
import tempfile
import threading
import unittest

ARGS = None
pb = pb_grpc = mapping = server = grpc = None
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SAMPLES = os.path.join(ROOT, "tools", "vico_bridge", "samples")


def load(name):
    with open(os.path.join(SAMPLES, name)) as f:
        return json.load(f)


class MappingTest(unittest.TestCase):
    def test_recorded_observation_maps_to_the_message(self):
        obs = load("observation.json")
        msg = mapping.observation_to_message(obs, pb)
        self.assertEqual((msg.width, msg.height), (2, 2))
        self.assertEqual(msg.rgb, bytes([120, 130, 140, 10, 20, 30, 255, 0, 0, 0, 255, 0]))
        self.assertEqual(struct.unpack("<4f", msg.depth), (1.5, 2.25, 0.0, 30.0))
        self.assertEqual(struct.unpack("<4i", msg.segmentation), (10001, 10001, 0, 101))
        self.assertEqual([(l.id, l.type, l.name) for l in msg.labels],
                         [(101, "agent", "Elizabeth Mensah"), (10001, "building", "Blue Fig Cafe")])
        self.assertEqual(len(msg.extrinsics), 16)
        self.assertEqual(msg.extrinsics[3], 12.5)
        self.assertAlmostEqual(msg.pose.yaw_deg, 90.0)
        self.assertEqual(msg.pose.position.y, 40.0)
        self.assertEqual(msg.current_place, "")
        self.assertEqual(msg.current_building, "Blue Fig Cafe")
        self.assertEqual(list(msg.accessible_places), ["Blue Fig Cafe"])
        self.assertEqual([(h.hand, h.name, h.item_id) for h in msg.held_objects], [(0, "flowers", 7)])
        self.assertEqual(msg.cash, 37.5)
        self.assertEqual(msg.vehicle, "")
        self.assertEqual(msg.current_time, "2024-06-03T09:15:00")
        self.assertEqual(msg.steps, 4500)
        self.assertEqual(msg.action_status, pb.COLLIDE)
        self.assertEqual(msg.events[0].speaker, "Elizabeth Mensah")
        self.assertEqual(msg.events[0].position.x, 14.0)
        self.assertEqual(msg.events[0].step, 4499)

    def test_bad_dictionaries_name_the_key(self):
        cases = {
            "rgb": lambda o: o["rgb"][0][0].__setitem__(0, 300),
            "depth": lambda o: o["depth"][0].__setitem__(0, math.nan),
            "extrinsics": lambda o: o.__setitem__("extrinsics", [[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
            "action_status": lambda o: o.__setitem__("action_status", "OOPS"),
            "segmentation": lambda o: o.__setitem__("segmentation", [[1, 2, 3]]),
        }
        for key, spoil in cases.items():
            obs = load("observation.json")
            spoil(obs)
            with self.assertRaises(mapping.MappingError) as caught:
                mapping.observation_to_message(obs, pb)
            self.assertTrue(str(caught.exception).startswith(key), str(caught.exception))

    def test_actions_round_trip(self):
        for d in load("actions.json"):
            msg = mapping.action_from_dict(d, pb)
            self.assertIsNotNone(msg.WhichOneof("kind"), d)
            self.assertEqual(mapping.action_to_dict(msg), d)
        self.assertIsNone(mapping.action_to_dict(pb.Action()))
        with self.assertRaises(mapping.MappingError):
            mapping.action_from_dict({"type": "fly"}, pb)

    def test_character_profile(self):
        c = mapping.character_to_message(load("character.json"), pb)
        self.assertEqual(c.name, "Elizabeth Mensah")
        self.assertEqual(c.values, "kindness, honesty")
        self.assertEqual(list(c.known_places), ["Juniper Lofts", "Blue Fig Cafe"])
        self.assertEqual(c.cash, 80.0)


class StandInEnv:
    """Stands in for ViCo's env: two agents, each step moves them by their move_forward."""

    def __init__(self):
        self.agent_names = ["Ann", "Bob"]
        self.profiles = [{"name": n, "age": 30} for n in self.agent_names]
        self.steps = 0
        self.x = [0.0, 0.0]

    def _obs(self):
        return {i: {"pose": [self.x[i], 0, 0, 0, 0, 0], "steps": self.steps, "action_status": "SUCCESS",
                    "current_time": f"step {self.steps}"} for i in range(2)}

    def reset(self):
        return self._obs()

    def step(self, actions):
        self.steps += 1
        for i, a in actions.items():
            if a and a["type"] == "move_forward":
                self.x[i] += a["arg1"]
        return self._obs()


class BridgeServerTest(unittest.TestCase):
    def setUp(self):
        from concurrent import futures
        self.server = grpc.server(futures.ThreadPoolExecutor(max_workers=8))
        pb_grpc.add_SimulatorServicer_to_server(server.make_servicer(StandInEnv(), pb, pb_grpc, 0), self.server)
        port = self.server.add_insecure_port("127.0.0.1:0")
        self.server.start()
        self.channel = grpc.insecure_channel(f"127.0.0.1:{port}")
        self.stub = pb_grpc.SimulatorStub(self.channel)

    def tearDown(self):
        self.channel.close()
        self.server.stop(None)

    def test_lockstep_over_the_bridge(self):
        for name in ("Ann", "Bob"):
            self.assertEqual(self.stub.Join(pb.JoinRequest(agent_name=name)).character.name, name)
        with self.assertRaises(grpc.RpcError) as caught:
            self.stub.Join(pb.JoinRequest(agent_name="Ann"))
        self.assertEqual(caught.exception.code(), grpc.StatusCode.ALREADY_EXISTS)
        seen = {}

        def walk(name, metres):
            steps = []
            for _ in range(3):
                action = pb.Action()
                action.move_forward.distance_m = metres
                steps.append(self.stub.Step(pb.StepRequest(agent_name=name, action=action)).observation)
            seen[name] = steps

        threads = [threading.Thread(target=walk, args=("Ann", 1.0)), threading.Thread(target=walk, args=("Bob", 2.0))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.assertEqual([o.steps for o in seen["Ann"]], [1, 2, 3])
        self.assertEqual([o.steps for o in seen["Bob"]], [1, 2, 3])
        self.assertEqual(seen["Bob"][-1].pose.position.x, 6.0)
        with self.assertRaises(grpc.RpcError) as caught:
            self.stub.Step(pb.StepRequest(agent_name="Zed"))
        self.assertEqual(caught.exception.code(), grpc.StatusCode.NOT_FOUND)


class EllaSimFromPythonTest(unittest.TestCase):
    def test_join_and_step_a_real_simulator(self):
        proc = subprocess.Popen([ARGS.ella_sim, "serve", "--preset", "dense_grid", "--size", "250", "--agents", "2",
                                 "--groups", "1", "--listen", "127.0.0.1:0", "--step-deadline-s", "0"],
                                stdout=subprocess.PIPE, text=True)
        try:
            line = proc.stdout.readline()
            port = int(line.rsplit(" ", 1)[1])
            channel = grpc.insecure_channel(f"127.0.0.1:{port}")
            stub = pb_grpc.SimulatorStub(channel)
            town = json.loads(stub.GetTown(pb.GetTownRequest()).town_json)
            names = [c["name"] for c in town["characters"]]
            camera = pb.CameraSpec(width=48, height=32, rgb=True, depth=True, segmentation=True)
            joined = stub.Join(pb.JoinRequest(agent_name=names[0], camera=camera))
            self.assertEqual(len(joined.observation.rgb), 48 * 32 * 3)
            self.assertEqual(len(joined.observation.depth), 48 * 32 * 4)
            self.assertTrue(joined.observation.labels)
            self.assertEqual(joined.character.residence, town["characters"][0]["residence"])
            action = pb.Action()
            action.turn_left.degrees = 90
            step = stub.Step(pb.StepRequest(agent_name=names[0], action=action)).observation
            self.assertEqual(step.steps, 1)
            self.assertAlmostEqual(step.pose.yaw_deg, (joined.observation.pose.yaw_deg + 90) % 360)
            channel.close()
        finally:
            proc.terminate()
            proc.wait(timeout=30)


def main():
    global ARGS, pb, pb_grpc, mapping, server, grpc
    parser = argparse.ArgumentParser()
    parser.add_argument("--ella-sim", required=True)
    parser.add_argument("--proto-dir", required=True)
    parser.add_argument("--protoc", required=True)
    parser.add_argument("--grpc-python-plugin", required=True)
    ARGS, rest = parser.parse_known_args()
    out = tempfile.mkdtemp(prefix="ella-sim-stubs-")
    subprocess.run([ARGS.protoc, "-I", ARGS.proto_dir, f"--python_out={out}", f"--grpc_out={out}",
                    f"--plugin=protoc-gen-grpc={ARGS.grpc_python_plugin}", "ella/sim/v1/simulator.proto"], check=True)
    sys.path.insert(0, out)
    sys.path.insert(0, os.path.join(ROOT, "tools", "vico_bridge"))
    import grpc as grpc_module
    from ella.sim.v1 import simulator_pb2, simulator_pb2_grpc
    from vico_bridge import mapping as mapping_module, server as server_module
    grpc, pb, pb_grpc, mapping, server = grpc_module, simulator_pb2, simulator_pb2_grpc, mapping_module, server_module
    unittest.main(argv=[sys.argv[0]] + rest)


if __name__ == "__main__":
    main()
