"""The ella.sim.v1.Simulator service around a ViCo environment, in ViCo's own process.

The environment object needs what ViCo's env gives: `agent_names` (list), `profiles` (list of
character dicts, same order), `reset()` -> {index: obs dict} and `step({index: action dict})` ->
{index: obs dict}. Lockstep as in ella-sim: the env steps when every joined agent has acted or
the per-step deadline passes; late agents send no action (None).

    python -m vico_bridge.server --stubs DIR --listen 127.0.0.1:50061  (inside ViCo: see README)
"""
import threading
import time

import grpc

from . import mapping


class Lockstep:
    def __init__(self, env, deadline_s):
        self.env = env
        self.deadline_s = deadline_s
        self.cond = threading.Condition()
        self.joined = set()
        self.pending = {}
        self.generation = 0
        self.deadline = None
        self.obs = env.reset()

    def act(self, index, action_dict):
        with self.cond:
            if index not in self.joined:
                raise KeyError("join first")
            if index in self.pending:
                raise RuntimeError("already acted in this step")
            self.pending[index] = action_dict
            if len(self.pending) == 1:
                self.deadline = time.monotonic() + self.deadline_s if self.deadline_s > 0 else None
            generation = self.generation
            if len(self.pending) == len(self.joined):
                self._advance()
            while self.generation == generation:
                timeout = None if self.deadline is None else max(0.0, self.deadline - time.monotonic())
                if not self.cond.wait(timeout) and self.generation == generation:
                    self._advance()
            return self.obs[index]

    def _advance(self):
        actions = {i: self.pending.get(i) for i in range(len(self.env.agent_names))}
        self.obs = self.env.step(actions)
        self.pending = {}
        self.generation += 1
        self.cond.notify_all()


def make_servicer(env, pb, pb_grpc, deadline_s=10.0):
    """A Simulator servicer over `env`; pb/pb_grpc: the generated simulator modules."""
    lockstep = Lockstep(env, deadline_s)

    def index_of(name, context):
        if name not in env.agent_names:
            context.abort(grpc.StatusCode.NOT_FOUND, f"agent_name: no character named {name}")
        return env.agent_names.index(name)

    def observation(index, context):
        try:
            return mapping.observation_to_message(lockstep.obs[index], pb)
        except mapping.MappingError as e:
            context.abort(grpc.StatusCode.INTERNAL, f"ViCo observation: {e}")

    class Servicer(pb_grpc.SimulatorServicer):
        def Join(self, request, context):
            index = index_of(request.agent_name, context)
            with lockstep.cond:
                if index in lockstep.joined:
                    context.abort(grpc.StatusCode.ALREADY_EXISTS, "agent_name: already joined")
                lockstep.joined.add(index)
            return pb.JoinResponse(character=mapping.character_to_message(env.profiles[index], pb),
                                   observation=observation(index, context))

        def Step(self, request, context):
            index = index_of(request.agent_name, context)
            try:
                lockstep.act(index, mapping.action_to_dict(request.action))
            except KeyError as e:
                context.abort(grpc.StatusCode.FAILED_PRECONDITION, f"agent_name: {e.args[0]}")
            except RuntimeError as e:
                context.abort(grpc.StatusCode.FAILED_PRECONDITION, str(e))
            return pb.StepResponse(observation=observation(index, context))

        def Leave(self, request, context):
            index = index_of(request.agent_name, context)
            with lockstep.cond:
                lockstep.joined.discard(index)
                lockstep.pending.pop(index, None)
                if lockstep.pending and len(lockstep.pending) == len(lockstep.joined):
                    lockstep._advance()
            return pb.LeaveResponse()

        def GetCharacter(self, request, context):
            return mapping.character_to_message(env.profiles[index_of(request.agent_name, context)], pb)

        def SetCommunityGoal(self, request, context):
            index = index_of(request.agent_name, context)
            if len(request.community_goal.encode()) > 4000:
                context.abort(grpc.StatusCode.INVALID_ARGUMENT, "community_goal: at most 4000 bytes")
            env.profiles[index]["community_goal"] = request.community_goal
            return mapping.character_to_message(env.profiles[index], pb)

    return Servicer()
