#!/usr/bin/env python3
"""Checks the deployment files agree with each other and with the code: docker/compose.yaml
(one agent service per character of the simulator's town, memory in both profiles, the token
read from the server's volume) and docker/k8s (one Envoy endpoint per StatefulSet replica,
hashed by stable name on the header the client sends, the signing key mounted where the
server reads it). Runs yamllint, and `docker-compose config`, where they are installed; no
Dockerfile linter is packaged for Debian 12."""
import argparse
import os
import re
import shutil
import subprocess
import sys
import unittest

import yaml

ROOT = None


def load(path):
    with open(os.path.join(ROOT, path)) as f:
        return list(yaml.safe_load_all(f))


def flag(args, name):
    return args[args.index(name) + 1]


class ComposeTest(unittest.TestCase):
    def setUp(self):
        self.compose = load("docker/compose.yaml")[0]
        self.services = self.compose["services"]

    def test_every_character_has_exactly_one_agent_service(self):
        agents = int(flag(self.services["sim"]["command"], "--agents"))
        characters = sorted(int(flag(s["command"], "--character"))
                            for name, s in self.services.items() if name.startswith("agent-"))
        self.assertEqual(characters, list(range(agents)))

    def test_agents_reach_the_services_by_name_with_the_servers_token(self):
        memory = self.services["memory"]
        self.assertIn("memory", memory["profiles"])
        self.assertIn("community", memory["profiles"])
        sim_listen = flag(self.services["sim"]["command"], "--listen")
        for name, s in self.services.items():
            if not name.startswith("agent-"):
                continue
            self.assertEqual(s["profiles"], ["community"], name)
            self.assertEqual(flag(s["command"], "--memory"), "memory:50051", name)
            self.assertEqual(flag(s["command"], "--sim"), "sim:" + sim_listen.split(":")[1], name)
            self.assertEqual(flag(s["command"], "--token-file"), "/var/lib/ella/admin-token")
            self.assertEqual(s["depends_on"]["memory"]["condition"], "service_healthy", name)
            self.assertTrue(any(v.startswith("ella-data:/var/lib/ella") for v in s["volumes"]))

    def test_a_compose_tool_accepts_the_file(self):
        tool = shutil.which("docker-compose")
        if tool is None:
            self.skipTest("no docker-compose installed")
        run = subprocess.run([tool, "-f", os.path.join(ROOT, "docker/compose.yaml"),
                              "--profile", "community", "config", "-q"],
                             capture_output=True, text=True)
        self.assertEqual(run.returncode, 0, run.stderr)


class LintTest(unittest.TestCase):
    def test_yamllint_finds_nothing(self):
        tool = shutil.which("yamllint")
        if tool is None:
            self.skipTest("no yamllint installed (scripts/setup-deps.sh installs it)")
        files = [os.path.join(ROOT, "docker", f)
                 for f in ("compose.yaml", "k8s/shards.yaml", "k8s/envoy.yaml")]
        run = subprocess.run([tool, "--strict", "-d",
                              "{extends: relaxed, rules: {line-length: {max: 120}}}", *files],
                             capture_output=True, text=True)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)


class KubernetesTest(unittest.TestCase):
    def setUp(self):
        self.docs = {d["kind"]: d for d in load("docker/k8s/shards.yaml") +
                     load("docker/k8s/envoy.yaml") if d["kind"] != "Service"}
        self.services = [d for d in load("docker/k8s/shards.yaml") + load("docker/k8s/envoy.yaml")
                         if d["kind"] == "Service"]
        self.envoy = yaml.safe_load(self.docs["ConfigMap"]["data"]["envoy.yaml"])

    def test_one_endpoint_per_replica_by_its_stable_name(self):
        shards = self.docs["StatefulSet"]
        headless = [s for s in self.services if s["spec"].get("clusterIP") == "None"]
        self.assertEqual([s["metadata"]["name"] for s in headless], [shards["spec"]["serviceName"]])
        cluster = self.envoy["static_resources"]["clusters"][0]
        self.assertEqual(cluster["lb_policy"], "RING_HASH")
        self.assertTrue(
            cluster["common_lb_config"]["consistent_hashing_lb_config"]["use_hostname_for_hashing"])
        endpoints = cluster["load_assignment"]["endpoints"][0]["lb_endpoints"]
        names = [e["endpoint"]["hostname"] for e in endpoints]
        expected = [f'{shards["metadata"]["name"]}-{i}.{shards["spec"]["serviceName"]}.'
                    for i in range(shards["spec"]["replicas"])]
        self.assertEqual([n[:len(x)] for n, x in zip(names, expected)], expected)
        self.assertEqual(len(names), len(expected))
        for e in endpoints:
            self.assertEqual(e["endpoint"]["address"]["socket_address"]["address"],
                             e["endpoint"]["hostname"])

    def test_envoy_hashes_the_header_the_client_sends(self):
        with open(os.path.join(ROOT, "client/include/ella/client/memory_client.h")) as f:
            header = re.search(r'kAgentHeader\[\] = "([^"]+)"', f.read()).group(1)
        with open(os.path.join(ROOT, "docker/nginx/ella-shards.conf")) as f:
            self.assertIn("hash $http_" + header.replace("-", "_") + " consistent", f.read())
        routes = self.envoy["static_resources"]["listeners"][0]["filter_chains"][0]["filters"][0][
            "typed_config"]["route_config"]["virtual_hosts"][0]["routes"]
        self.assertEqual(routes[0]["route"]["hash_policy"], [{"header": {"header_name": header}}])
        self.assertNotIn("retry_policy", routes[0]["route"])

    def test_shards_read_the_mounted_signing_key(self):
        spec = self.docs["StatefulSet"]["spec"]["template"]["spec"]
        container = spec["containers"][0]
        key = flag(container["args"], "--token_signing_key_file")
        mounts = {m["name"]: m["mountPath"] for m in container["volumeMounts"]}
        secret = [v for v in spec["volumes"] if "secret" in v][0]
        self.assertTrue(key.startswith(mounts[secret["name"]] + "/"), key)
        self.assertIn("--auth", container["args"])
        self.assertEqual(container["readinessProbe"]["grpc"]["port"],
                         int(flag(container["args"], "--listen").split(":")[1]))


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--root", required=True)
    args, rest = parser.parse_known_args()
    ROOT = args.root
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
