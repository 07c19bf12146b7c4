#!/usr/bin/env python3
"""Cross-language API test: a Python client generated from the unchanged .proto files.

Generates grpcio stubs with protoc and grpc_python_plugin into a temp dir, starts the real
ella-memory-server on an ephemeral loopback port, and checks that creating agents, adding events
and retrieving work from Python and give exactly the ranking of the paper's formula computed
here in Python. Also: health checking, reflection, SIGTERM durability and the README's ellactl
walk-through.
"""
import argparse
import json
import math
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import unittest

ARGS = None
STUBS = None  # modules generated from the proto files


def generate_stubs(out_dir):
    protos = [
        "ella/memory/v1/types.proto",
        "ella/memory/v1/agent_registry.proto",
        "ella/memory/v1/episodic_memory.proto",
        "ella/memory/v1/semantic_memory.proto",
        "ella/memory/v1/spatial_memory.proto",
    ]
    subprocess.run(
        [ARGS.protoc, "-I", ARGS.proto_dir, "-I", "/usr/include", f"--python_out={out_dir}",
         f"--grpc_out={out_dir}", f"--plugin=protoc-gen-grpc={ARGS.grpc_python_plugin}"]
        + protos, check=True)
    sys.path.insert(0, out_dir)
    from ella.memory.v1 import agent_registry_pb2, agent_registry_pb2_grpc
    from ella.memory.v1 import episodic_memory_pb2, episodic_memory_pb2_grpc, types_pb2
    from ella.memory.v1 import semantic_memory_pb2, semantic_memory_pb2_grpc
    from ella.memory.v1 import spatial_memory_pb2, spatial_memory_pb2_grpc
    return argparse.Namespace(reg=agent_registry_pb2, reg_grpc=agent_registry_pb2_grpc,
                              spa=spatial_memory_pb2, spa_grpc=spatial_memory_pb2_grpc,
                              epi=episodic_memory_pb2, epi_grpc=episodic_memory_pb2_grpc,
                              sem=semantic_memory_pb2, sem_grpc=semantic_memory_pb2_grpc,
                              types=types_pb2)


class Server:
    """ella-memory-server as a child process; the address comes from its one stdout line."""

    def __init__(self, data_dir, *flags):
        self.proc = subprocess.Popen(
            [ARGS.server, "--listen=127.0.0.1:0", f"--data-dir={data_dir}", "--log_level=warn",
             *flags],
            stdout=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()  # blocks until the server is listening (or exits)
        if "listening on" not in line:
            raise RuntimeError(f"server did not start: {line!r}, exit {self.proc.wait()}")
        self.address = line.strip().rsplit(" ", 1)[1]

    def stop(self, sig=signal.SIGTERM):
        self.proc.send_signal(sig)
        code = self.proc.wait(timeout=60)
        self.proc.stdout.close()
        return code


def micros(ts):
    return ts.seconds * 1000000 + ts.nanos // 1000


def cosine(a, b):
    # Same order of double operations as the server, so scores agree to the last bits.
    dot = na = nb = 0.0
    for x, y in zip(a, b):
        dot += x * y
        na += x * x
        nb += y * y
    if na == 0.0 or nb == 0.0:
        return 0.0
    return dot / (math.sqrt(na) * math.sqrt(nb))


def formula_ranking(events, query, eps=1.0, lam=1.0, weights=(1.0, 1.0, 1.0)):
    """DESIGN section 5 written out independently of the server: [(event_id, score)]."""
    t_q = micros(query.time)
    use_prox = query.HasField("location")
    use_rel = len(query.text_embedding) > 0
    raw = []
    for e in events:
        prox = 0.0
        if use_prox:
            if e.HasField("location"):
                dx = e.location.x - query.location.x
                dy = e.location.y - query.location.y
                dz = e.location.z - query.location.z
                prox = 1.0 / (math.sqrt(dx * dx + dy * dy + dz * dz) + eps)
        rel = cosine(query.text_embedding, e.text_embedding) if use_rel and e.text_embedding else 0.0
        hours = max(0.0, float(t_q - micros(e.last_accessed_at))) / 3.6e9
        raw.append((e.event_id, prox, rel, math.exp(-lam * hours)))

    def normaliser(values):
        lo, hi = min(values), max(values)
        return (lambda v: 0.5) if hi == lo else (lambda v: (v - lo) / (hi - lo))

    n_prox = normaliser([r[1] for r in raw])
    n_rel = normaliser([r[2] for r in raw])
    n_rec = normaliser([r[3] for r in raw])
    w_prox, w_rel, w_rec = weights
    w_sum = (w_prox if use_prox else 0.0) + (w_rel if use_rel else 0.0) + w_rec
    scored = []
    for event_id, prox, rel, rec in raw:
        total = 0.0
        if use_prox:
            total += w_prox * n_prox(prox)
        if use_rel:
            total += w_rel * n_rel(rel)
        total += w_rec * n_rec(rec)
        scored.append((event_id, total / w_sum))
    scored.sort(key=lambda s: (-s[1], -s[0]))
    return scored[: query.top_k]


class ApiTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import grpc
        cls.grpc = grpc
        cls.tmp = tempfile.mkdtemp(prefix="ella-py-")
        cls.data_dir = os.path.join(cls.tmp, "data")
        cls.server = Server(cls.data_dir)
        cls.connect()

    @classmethod
    def connect(cls):
        cls.channel = cls.grpc.insecure_channel(cls.server.address)
        cls.grpc.channel_ready_future(cls.channel).result(timeout=30)
        cls.registry = STUBS.reg_grpc.AgentRegistryStub(cls.channel)
        cls.episodic = STUBS.epi_grpc.EpisodicMemoryStub(cls.channel)
        cls.semantic = STUBS.sem_grpc.SemanticMemoryStub(cls.channel)
        cls.spatial = STUBS.spa_grpc.SpatialMemoryStub(cls.channel)

    @classmethod
    def tearDownClass(cls):
        cls.channel.close()
        code = cls.server.stop()
        shutil.rmtree(cls.tmp, ignore_errors=True)
        if code != 0:  # e.g. a sanitizer report in the server
            raise RuntimeError(f"ella-memory-server exited with {code}")

    def make_events(self, rng, count, base_seconds):
        places = ["Cafe", "Park", "Library", "Market"]
        events = []
        for i in range(count):
            e = STUBS.epi.Event(description=f"event {i} at {places[i % 4]}", place=places[i % 4],
                                kind="observation")
            e.created_at.seconds = base_seconds + i * 7
            if i % 9 != 0:  # some events have no known position
                e.location.x, e.location.y = rng.uniform(0, 600), rng.uniform(0, 600)
            e.text_embedding.extend(rng.gauss(0, 1) for _ in range(384))
            events.append(e)
        return events

    def all_events(self, agent):
        return list(self.episodic.ListEvents(STUBS.epi.ListEventsRequest(agent_id=agent)))

    def test_1_python_client_gets_exactly_the_formulas_ranking(self):
        rng = random.Random(7)
        agent = self.registry.CreateAgent(STUBS.reg.CreateAgentRequest(agent_id="py-alice"))
        self.assertEqual(agent.text_dim, 384)
        ids = []
        for start in range(0, 300, 100):
            reply = self.episodic.AddEvents(STUBS.epi.AddEventsRequest(
                agent_id="py-alice", events=self.make_events(rng, 100, 1746090000 + start * 7)))
            ids.extend(reply.event_ids)
        self.assertEqual(ids, list(range(1, 301)))
        events = self.all_events("py-alice")
        self.assertEqual(len(events), 300)

        cases = [dict(), dict(weights=(2.0, 1.0, 0.5)), dict(eps=0.3, lam=0.05),
                 dict(no_location=True), dict(place="Park")]
        for case in cases:
            q = STUBS.epi.RetrieveRequest(agent_id="py-alice", top_k=15, read_only=True)
            q.time.seconds = 1746090000 + 5000
            if not case.get("no_location"):
                q.location.x, q.location.y = 300.0, 300.0
            q.text_embedding.extend(rng.gauss(0, 1) for _ in range(384))
            if "weights" in case:
                w = case["weights"]
                q.weights.proximity, q.weights.relevance, q.weights.recency = w
            if "eps" in case:
                q.epsilon_m, q.recency_decay_per_hour = case["eps"], case["lam"]
            candidates = events
            if "place" in case:
                q.filter.places.append(case["place"])
                candidates = [e for e in events if e.place == case["place"]]
            reply = self.episodic.Retrieve(q)
            expected = formula_ranking(candidates, q, eps=case.get("eps", 1.0),
                                       lam=case.get("lam", 1.0),
                                       weights=case.get("weights", (1.0, 1.0, 1.0)))
            got = [(r.event.event_id, r.score) for r in reply.results]
            self.assertEqual([g[0] for g in got], [e[0] for e in expected], case)
            for (_, s_got), (_, s_exp) in zip(got, expected):
                self.assertTrue(math.isclose(s_got, s_exp, rel_tol=1e-9, abs_tol=1e-12), case)
            self.assertEqual(reply.stats.candidates, len(candidates))

        # A retrieval that is not read-only marks its results as accessed at the query time.
        q = STUBS.epi.RetrieveRequest(agent_id="py-alice", top_k=3)
        q.time.seconds = 1746090000 + 9000
        q.weights.relevance = 1.0  # relevance alone: the event whose own embedding is the query
        q.text_embedding.extend(events[10].text_embedding)
        reply = self.episodic.Retrieve(q)
        self.assertEqual(reply.results[0].event.event_id, events[10].event_id)
        stored = self.episodic.GetEvent(STUBS.epi.GetEventRequest(
            agent_id="py-alice", event_id=events[10].event_id))
        self.assertEqual(stored.last_accessed_at.seconds, q.time.seconds)

    def test_2_bad_input_is_invalid_argument_naming_the_field(self):
        self.registry.CreateAgent(STUBS.reg.CreateAgentRequest(agent_id="py-bad"))
        e = STUBS.epi.Event(description="x")
        e.created_at.seconds = 1
        e.text_embedding.extend([1.0] * 10)
        with self.assertRaises(self.grpc.RpcError) as err:
            self.episodic.AddEvents(STUBS.epi.AddEventsRequest(agent_id="py-bad", events=[e]))
        self.assertEqual(err.exception.code(), self.grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("events[0].text_embedding", err.exception.details())
        with self.assertRaises(self.grpc.RpcError) as err:
            self.registry.GetAgent(STUBS.reg.GetAgentRequest(agent_id="py-nobody"))
        self.assertEqual(err.exception.code(), self.grpc.StatusCode.NOT_FOUND)

    def test_3_health_and_reflection_are_served(self):
        check = self.channel.unary_unary("/grpc.health.v1.Health/Check")
        self.assertEqual(check(b""), b"\x08\x01")  # HealthCheckResponse{status: SERVING}
        info = self.channel.stream_stream(
            "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo")
        replies = b"".join(info(iter([b"\x3a\x00"])))  # ServerReflectionRequest{list_services}
        for service in (b"ella.memory.v1.AgentRegistry", b"ella.memory.v1.EpisodicMemory",
                        b"grpc.health.v1.Health"):
            self.assertIn(service, replies)

    def test_4_acknowledged_writes_survive_sigterm_and_restart(self):
        cls = type(self)
        self.registry.CreateAgent(STUBS.reg.CreateAgentRequest(agent_id="py-durable"))
        rng = random.Random(11)
        self.episodic.AddEvents(STUBS.epi.AddEventsRequest(
            agent_id="py-durable", events=self.make_events(rng, 50, 1746100000)))
        q = STUBS.epi.RetrieveRequest(agent_id="py-durable", top_k=10, read_only=True)
        q.time.seconds = 1746103600
        q.location.x = 100.0
        q.text_embedding.extend(rng.gauss(0, 1) for _ in range(384))
        before = [(r.event.event_id, r.score) for r in self.episodic.Retrieve(q).results]
        cls.channel.close()
        self.assertEqual(cls.server.stop(signal.SIGTERM), 0)
        cls.server = Server(cls.data_dir)
        cls.connect()
        agent = cls.registry.GetAgent(STUBS.reg.GetAgentRequest(agent_id="py-durable"))
        self.assertEqual(agent.event_count, 50)
        after = [(r.event.event_id, r.score) for r in cls.episodic.Retrieve(q).results]
        self.assertEqual(before, after)

    def test_5_readme_ellactl_walkthrough(self):
        def ellactl(*words):
            out = subprocess.run([ARGS.ellactl, "--server", self.server.address, *words],
                                 capture_output=True, text=True)
            self.assertEqual(out.returncode, 0, out.stderr)
            return out.stdout

        ellactl("agents", "create", "py-walk", "--display-name", "Walk Through")
        jsonl = os.path.join(self.tmp, "events.jsonl")
        with open(jsonl, "w") as f:
            f.write(json.dumps({"time": "2025-05-01T09:00:00Z", "location": [10, 20, 0],
                                "place": "Cafe", "description": "Bob invited me to a party"}) + "\n")
            f.write(json.dumps({"time": "2025-05-01T09:30:00Z", "location": [300, 300],
                                "place": "Market", "description": "bought apples"}) + "\n")
        self.assertIn("added 2 events", ellactl("events", "add", "py-walk", "--file", jsonl))
        ellactl("events", "add", "py-walk", "--time", "2025-05-01 10:00", "--location", "12,22",
                "--place", "Cafe", "--description", "Carol said the party moves to the park")
        table = ellactl("retrieve", "py-walk", "--time", "2025-05-01 12:00", "--text",
                        "party", "--location", "10,20", "-k", "2")
        self.assertIn("candidates", table)
        reply = json.loads(ellactl("--json", "retrieve", "py-walk", "--time", "2025-05-01 12:00",
                                   "--text", "party", "-k", "3", "--read-only"))
        descriptions = [r["event"]["description"] for r in reply["results"]]
        self.assertEqual(len(descriptions), 3)
        self.assertIn("party", descriptions[0])
        self.assertNotIn("apples", " ".join(descriptions[:2]))
        listed = ellactl("--json", "events", "list", "py-walk").strip().splitlines()
        self.assertEqual(len(listed), 3)
        self.assertIn("deleted 1 event", ellactl("events", "delete", "py-walk", "2"))
        # Deleting it again: NOT_FOUND for the whole call, exit status 1.
        again = subprocess.run([ARGS.ellactl, "--server", self.server.address, "events",
                                "delete", "py-walk", "1", "2"], capture_output=True, text=True)
        self.assertEqual(again.returncode, 1)
        self.assertIn("NOT_FOUND", again.stderr)
        self.assertEqual(len(ellactl("--json", "events", "list", "py-walk").splitlines()), 2)
        # Help anywhere exits 0; a typo names the word and the nearest command.
        for words in (["-h"], ["events", "add", "--help"], ["retrieve", "-h"]):
            shown = subprocess.run([ARGS.ellactl, *words], capture_output=True, text=True)
            self.assertEqual(shown.returncode, 0, words)
            self.assertIn("ellactl", shown.stdout)
        typo = subprocess.run([ARGS.ellactl, "agents", "creat", "carl"], capture_output=True,
                              text=True)
        self.assertEqual(typo.returncode, 2)
        self.assertIn('did you mean "agents create"', typo.stderr)
        self.assertLess(len(typo.stderr.splitlines()), 5)
        bad = subprocess.run([ARGS.ellactl, "--server", self.server.address, "agents", "get",
                              "py-nobody"], capture_output=True, text=True)
        self.assertEqual(bad.returncode, 1)
        self.assertIn("NOT_FOUND", bad.stderr)

    def test_7_semantic_memory_from_python_and_the_readme_verbs(self):
        self.registry.CreateAgent(STUBS.reg.CreateAgentRequest(agent_id="py-bob"))
        seed = {"name": "Bob", "living_place": "Bob's House",
                "known_places": [{"name": "Old Cafe", "type": "food", "location": [10, 20]}],
                "familiar_agents": [{"name": "Alice", "relation": "friend"}],
                "groups": [{"name": "Red Team", "place": "Old Cafe", "members": ["Bob", "Alice"]},
                           {"name": "Blue Team", "place": "Library", "members": ["Carol"]}]}
        request = STUBS.sem.ImportSeedKnowledgeRequest(agent_id="py-bob", json=json.dumps(seed))
        request.time.seconds = 1746090000
        imported = self.semantic.ImportSeedKnowledge(request)
        self.assertEqual(imported.items, 8)
        again = self.semantic.ImportSeedKnowledge(request)  # idempotent: nothing added
        self.assertEqual((again.items, again.unchanged_items), (0, 8))
        q = STUBS.sem.MultiHopRequest(agent_id="py-bob", text="Where does Bob's group meet?",
                                      top_k=3)
        q.filter.valid_at.seconds = 1746090000 + 3600
        reply = self.semantic.MultiHop(q)
        self.assertEqual(list(reply.seeds), ["bob"])
        self.assertEqual(reply.results[0].item.object, "Old Cafe")
        self.assertEqual(reply.results[0].item.predicate, "meets_at")
        bad = STUBS.sem.AddKnowledgeRequest(agent_id="py-bob")
        bad.items.add(subject="Bob", predicate="knows", object="Zed").valid_from.seconds = 1
        with self.assertRaises(self.grpc.RpcError) as caught:
            self.semantic.AddKnowledge(bad)
        self.assertEqual(caught.exception.code(), self.grpc.StatusCode.NOT_FOUND)
        self.assertIn("items[0].object", caught.exception.details())

        def ellactl(*words):
            out = subprocess.run([ARGS.ellactl, "--server", self.server.address, *words],
                                 capture_output=True, text=True)
            self.assertEqual(out.returncode, 0, out.stderr)
            return out.stdout

        self.assertIn("closed 1 older values",
                      ellactl("knowledge", "add", "py-bob", "Bob", "lives_at", "Oak Avenue",
                              "--time", "2025-05-01 12:00", "--create-nodes"))
        history = [json.loads(line) for line in
                   ellactl("--json", "knowledge", "history", "py-bob", "Bob", "lives_at")
                   .splitlines()]
        self.assertEqual([h["object"] for h in history], ["Bob's House", "Oak Avenue"])
        self.assertEqual(history[0]["validTo"], "2025-05-01T12:00:00Z")
        self.assertIn("Red Team", ellactl("knowledge", "neighbors", "py-bob", "Bob"))
        context = json.loads(ellactl("--json", "context", "py-bob", "Where does Bob's group meet?",
                                     "--time", "2025-05-01 13:00", "--read-only"))
        self.assertEqual(context["items"][0]["item"]["object"], "Old Cafe")
        dot = os.path.join(self.tmp, "bob.dot")
        self.assertIn("wrote", ellactl("graph", "py-bob", "--out", dot))
        with open(dot) as f:
            self.assertIn('"red team" -> "old cafe" [label="meets_at"]', f.read())
        graph = json.loads(ellactl("--json", "graph", "py-bob", "--out", dot))
        self.assertEqual(graph["dot"], dot)
        self.assertGreater(graph["items"], 0)
        # Knowledge from a JSON-lines file in the seed format's keys, --time for lines without.
        items = os.path.join(self.tmp, "items.jsonl")
        with open(items, "w") as f:
            f.write(json.dumps({"subject": "Alice", "predicate": "likes", "value": "tea"}) + "\n")
            f.write(json.dumps({"subject": "Alice", "predicate": "member_of",
                                "object": "Red Team"}) + "\n")
        self.assertIn("added 1 items, 1 already known",
                      ellactl("knowledge", "add", "py-bob", "--file", items, "--time",
                              "2025-05-01 12:00"))
        with open(items, "a") as f:
            f.write(json.dumps({"subject": "Alice", "predicate": "likes", "valeu": "tea"}) + "\n")
        typo = subprocess.run([ARGS.ellactl, "--server", self.server.address, "knowledge", "add",
                               "py-bob", "--file", items, "--time", "2025-05-01 12:00"],
                              capture_output=True, text=True)
        self.assertEqual(typo.returncode, 2)
        self.assertIn("items.jsonl:3", typo.stderr)
        self.assertIn('"valeu"', typo.stderr)

    def test_8_spatial_memory_from_python_and_the_readme_verbs(self):
        """Voxel blocks packed by hand in Python: 20 m x 20 m of ground with a 2 m wall across
        x = 10 m except a gap at y in [8, 12); the occupancy map and a path through the gap."""
        self.registry.CreateAgent(STUBS.reg.CreateAgentRequest(agent_id="py-walker"))
        blocks = {}
        def voxel(x, y, z):  # 0.1 m voxels, 8 x 8 x 8 per block, x fastest within a block
            key = (x // 8, y // 8, z // 8)
            blocks.setdefault(key, set()).add(((z % 8) * 8 + y % 8) * 8 + x % 8)
        for x in range(200):
            for y in range(200):
                voxel(x, y, -1)  # ground: the voxel just below z = 0
                if x in (100, 101) and not 80 <= y < 120:
                    for z in range(20):
                        voxel(x, y, z)
        request = STUBS.spa.IntegrateVoxelsRequest(agent_id="py-walker", voxel_size_m=0.1)
        for (bx, by, bz), indices in sorted(blocks.items()):
            b = request.blocks.add(x=bx, y=by, z=bz)
            b.indices.extend(sorted(indices))
            b.hits.extend([1] * len(indices))
        reply = self.spatial.IntegrateVoxels(request)
        self.assertEqual(reply.voxels_added, 200 * 200 + 2 * 160 * 20)
        occupancy = self.spatial.GetOccupancyMap(STUBS.spa.GetOccupancyMapRequest(
            agent_id="py-walker", include_cells=True, max_side=200))
        self.assertEqual((occupancy.width, occupancy.height), (200, 200))
        cell = lambda x, y: occupancy.cells[y * occupancy.width + x]
        self.assertEqual(cell(50, 50), STUBS.spa.CELL_STATE_FREE)
        self.assertEqual(cell(100, 50), STUBS.spa.CELL_STATE_OBSTACLE)
        self.assertEqual(cell(100, 100), STUBS.spa.CELL_STATE_FREE)  # the gap
        plan = STUBS.spa.PlanPathRequest(agent_id="py-walker", heuristic_weight=1)
        plan.start.x, plan.start.y = 2, 2
        plan.goal.min_x = plan.goal.max_x = 18
        plan.goal.min_y = plan.goal.max_y = 2
        path = self.spatial.PlanPath(plan)
        self.assertTrue(path.found)
        crossing = [(a, b) for a, b in zip(path.waypoints, path.waypoints[1:])
                    if (a.x - 10.1) * (b.x - 10.1) <= 0]
        self.assertTrue(crossing)
        for a, b in crossing:
            y = a.y + (10.1 - a.x) / ((b.x - a.x) or 1e-9) * (b.y - a.y)
            self.assertTrue(8 <= y < 12, f"crossed the wall at y = {y}")
        bad = STUBS.spa.IntegrateVoxelsRequest(agent_id="py-walker", voxel_size_m=0.1)
        bad.blocks.add(indices=[1, 2], hits=[1])
        with self.assertRaises(self.grpc.RpcError) as caught:
            self.spatial.IntegrateVoxels(bad)
        self.assertEqual(caught.exception.code(), self.grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("blocks[0].hits", caught.exception.details())

        def ellactl(*words):
            out = subprocess.run([ARGS.ellactl, "--server", self.server.address, *words],
                                 capture_output=True, text=True)
            self.assertEqual(out.returncode, 0, out.stderr)
            return out.stdout
        self.assertIn("(open space)", ellactl("places", "py-walker"))
        png = os.path.join(self.tmp, "walker.png")
        self.assertIn("200x200 cells", ellactl("map", "py-walker", "--png", png,
                                               "--from", "2,2", "--to", "18,2"))
        with open(png, "rb") as f:
            self.assertEqual(f.read(4), b"\x89PNG")
        route = ellactl("path", "py-walker", "--from", "2,2", "--to", "18,2")
        self.assertIn("cells expanded", route)

    def test_9_readme_spatial_walkthrough_from_simulator_frames(self):
        """ella-sim writes a walk's frames; ellactl integrate turns one agent's into a map."""
        frames = os.path.join(self.tmp, "frames")
        subprocess.run([ARGS.sim, "run", "--preset", "old_town", "--seed", "2", "--steps", "20",
                        "--width", "64", "--height", "64", "--frames", frames,
                        "--frame-every", "10"], check=True, capture_output=True)
        first = sorted(f for f in os.listdir(frames) if f.endswith(".json"))[0]
        with open(os.path.join(frames, first)) as f:
            meta = json.load(f)
        self.assertEqual(len(meta["extrinsic"]), 16)
        mine = sorted(os.path.join(frames, f) for f in os.listdir(frames)
                      if f.startswith(first.rsplit("_", 1)[0] + "_") and f.endswith(".json"))
        self.assertEqual(len(mine), 2)  # steps 0 and 10

        def ellactl(*words, code=0):
            out = subprocess.run([ARGS.ellactl, "--server", self.server.address, *words],
                                 capture_output=True, text=True)
            self.assertEqual(out.returncode, code, out.stderr)
            return out.stdout + out.stderr
        self.registry.CreateAgent(STUBS.reg.CreateAgentRequest(agent_id="py-carl"))
        done = json.loads(ellactl("--json", "integrate", "py-carl", *mine))
        self.assertEqual(done["frames"], 2)
        self.assertGreater(int(done["voxelsAdded"]), 1000)
        places = [json.loads(line) for line in
                  ellactl("--json", "places", "py-carl").splitlines()]
        self.assertEqual(len(places), 1)
        x, y = meta["extrinsic"][3], meta["extrinsic"][7]  # the camera's position
        route = ellactl("--json", "path", "py-carl", "--from", f"{x},{y}",
                        "--to", f"{x + 3},{y + 3}")
        self.assertTrue(json.loads(route)["found"])
        broken = os.path.join(self.tmp, "broken.json")
        with open(broken, "w") as f:
            json.dump(dict(meta, extrinsic=[1, 0, 0]), f)
        self.assertIn("extrinsic", ellactl("integrate", "py-carl", broken, code=2))

    def test_6_auth_tokens_and_checkpoint_through_ellactl_and_python(self):
        data_dir = tempfile.mkdtemp(prefix="ella-auth-")
        server = Server(os.path.join(data_dir, "db"), "--auth")
        try:
            with open(os.path.join(data_dir, "db", "admin-token")) as f:
                admin = f.read().strip()

            def ellactl(token, *words, code=0):
                run = subprocess.run([ARGS.ellactl, "--server", server.address, "--token", token,
                                      *words], capture_output=True, text=True)
                self.assertEqual(run.returncode, code, run.stderr)
                return run.stdout if code == 0 else run.stderr

            ellactl(admin, "agents", "create", "alice")
            ellactl(admin, "agents", "create", "bob")
            created = json.loads(ellactl(admin, "--json", "admin", "tokens", "create", "--role",
                                         "agent", "--agent", "alice", "--name", "alice"))
            alice = created["secret"]
            ellactl(alice, "events", "add", "alice", "--time", "2025-05-01 09:00",
                    "--description", "a latte at the cafe")
            self.assertIn("PERMISSION_DENIED",
                          ellactl(alice, "events", "list", "bob", code=1))
            self.assertIn("UNAUTHENTICATED", ellactl("", "agents", "list", code=1))
            listed = ellactl(admin, "admin", "tokens", "list")
            self.assertIn(created["token"]["tokenId"], listed)
            self.assertNotIn(alice, listed)

            # Any language: the token is gRPC metadata.
            channel = self.grpc.insecure_channel(server.address)
            stub = STUBS.reg_grpc.AgentRegistryStub(channel)
            reply = stub.ListAgents(STUBS.reg.ListAgentsRequest(),
                                    metadata=[("authorization", "Bearer " + alice)])
            self.assertEqual([a.agent_id for a in reply.agents], ["alice"])
            with self.assertRaises(self.grpc.RpcError) as denied:
                stub.GetAgent(STUBS.reg.GetAgentRequest(agent_id="bob"),
                              metadata=[("authorization", "Bearer " + alice)])
            self.assertEqual(denied.exception.code(), self.grpc.StatusCode.PERMISSION_DENIED)
            channel.close()

            backup = os.path.join(data_dir, "backup")
            self.assertIn("checkpoint written", ellactl(admin, "admin", "checkpoint", "--out", backup))
            ellactl(admin, "admin", "tokens", "revoke", created["token"]["tokenId"])
            self.assertIn("UNAUTHENTICATED", ellactl(alice, "agents", "get", "alice", code=1))
        finally:
            server.stop()
        restored = Server(backup)  # loopback, auth off: the copy holds alice's event
        try:
            run = subprocess.run([ARGS.ellactl, "--server", restored.address, "--json", "events",
                                  "list", "alice"], capture_output=True, text=True, check=True)
            self.assertIn("a latte at the cafe", run.stdout)
        finally:
            restored.stop()
            shutil.rmtree(data_dir, ignore_errors=True)

    def test_10_shard_fanout_with_signed_tokens_through_ellactl(self):
        data_dir = tempfile.mkdtemp(prefix="ella-shards-")
        key = os.path.join(data_dir, "ella-token.key")
        with open(key, "w") as f:
            f.write("a deployment-wide token signing key of 32 bytes or more\n")
        os.chmod(key, 0o600)
        shards = [Server(os.path.join(data_dir, name), "--auth", "--token_signing_key_file=" + key)
                  for name in ("shard-0", "shard-1")]
        try:
            with open(os.path.join(data_dir, "shard-0", "admin-token")) as f:
                admin = f.read().strip()
            shard_list = ",".join(s.address for s in shards)

            def ellactl(*words, code=0, token=admin):
                run = subprocess.run([ARGS.ellactl, "--token", token, *words],
                                     capture_output=True, text=True)
                self.assertEqual(run.returncode, code, run.stderr)
                return run.stdout if code == 0 else run.stderr

            # Shard 0's admin token is signed: it works on shard 1 as well.
            ellactl("--server", shards[0].address, "agents", "create", "alice")
            ellactl("--server", shards[1].address, "agents", "create", "bob")
            listed = ellactl("--shards", shard_list, "agents", "list")
            self.assertIn("alice", listed)
            self.assertIn("bob", listed)
            self.assertNotIn("alice", ellactl("--server", shards[1].address, "agents", "list"))

            created = json.loads(ellactl("--shards", shard_list, "--json", "admin", "tokens",
                                         "create", "--role", "agent", "--agent", "bob"))
            bob = created["secret"]
            ellactl("--server", shards[1].address, "agents", "get", "bob", token=bob)
            ellactl("--shards", shard_list, "admin", "tokens", "revoke",
                    created["token"]["tokenId"])
            self.assertIn("UNAUTHENTICATED", ellactl("--server", shards[1].address, "agents",
                                                     "get", "bob", token=bob, code=1))
            self.assertIn("revoked signed tokens: " + created["token"]["tokenId"],
                          ellactl("--shards", shard_list, "admin", "tokens", "list"))
            self.assertIn("copied 0 revocations",
                          ellactl("--shards", shard_list, "admin", "tokens", "sync"))
            self.assertIn("--shards", ellactl("admin", "tokens", "sync", code=2))
        finally:
            for s in shards:
                s.stop()
            shutil.rmtree(data_dir, ignore_errors=True)


def main():
    global ARGS, STUBS
    parser = argparse.ArgumentParser()
    for flag in ("--server", "--ellactl", "--sim", "--proto-dir", "--protoc",
                 "--grpc-python-plugin"):
        parser.add_argument(flag, required=True)
    ARGS, rest = parser.parse_known_args()
    stub_dir = tempfile.mkdtemp(prefix="ella-stubs-")
    try:
        STUBS = generate_stubs(stub_dir)
        result = unittest.main(argv=[sys.argv[0]] + rest, exit=False, verbosity=2).result
    finally:
        shutil.rmtree(stub_dir, ignore_errors=True)
    sys.exit(0 if result.wasSuccessful() else 1)


if __name__ == "__main__":
    main()
