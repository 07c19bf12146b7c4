"""ViCo dictionaries <-> ella.sim.v1 messages.

ViCo's `get_obs()` gives, per agent, a dictionary with the keys below; images are numpy arrays
there (H x W x 3 uint8 RGB, H x W float32 depth in metres, H x W int32 instance ids) and nested
lists in recorded samples: both are accepted. `env.step()` takes one action dictionary per agent
({"type": ..., "arg1": ..., "arg2": ...}).

Observation keys: rgb, depth, segmentation, seg_labels ({id: (type, name)}), fov, extrinsics
(4x4), pose ([x, y, z, roll, pitch, yaw] with yaw in radians), current_place, current_building,
accessible_places, held_objects (two entries, one per hand: None or {"id", "name", ...}), cash,
current_vehicle, current_time (ISO string or datetime), steps, action_status ("SUCCESS",
"ONGOING", "COLLIDE", "FAIL"), action_explanation, events (speech: {"speaker", "content",
"position": [x, y, z], "time"}).
"""
import array
import math
import sys

ACTION_STATUSES = ("SUCCESS", "ONGOING", "COLLIDE", "FAIL")


class MappingError(ValueError):
    """A dictionary or message that cannot be mapped; the message names the key or field."""


def _flatten(value, depth):
    """Rows of rows (or a numpy array) -> a flat list, with the row sizes checked."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    flat = []

    def walk(v, level):
        if level == depth:
            flat.append(v)
            return
        for item in v:
            walk(item, level + 1)

    walk(value, 0)
    return flat


def _image_size(key, value, channels):
    rows = value.tolist() if hasattr(value, "tolist") else value
    if not isinstance(rows, list) or not rows or not isinstance(rows[0], list):
        raise MappingError(f"{key}: expected an H x W{' x 3' if channels else ''} array")
    height, width = len(rows), len(rows[0])
    if any(len(r) != width for r in rows):
        raise MappingError(f"{key}: rows of different lengths")
    if channels and any(len(px) != channels for r in rows for px in r):
        raise MappingError(f"{key}: expected {channels} channels per pixel")
    return width, height


def _little_endian(a):
    if sys.byteorder != "little":
        a.byteswap()
    return a.tobytes()


def observation_to_message(obs, pb):
    """ViCo observation dict -> pb.Observation (pb: the generated simulator_pb2 module)."""
    out = pb.Observation()
    size = None
    if obs.get("rgb") is not None:
        size = _image_size("rgb", obs["rgb"], 3)
        pixels = _flatten(obs["rgb"], 3)
        if any(not 0 <= int(c) <= 255 for c in pixels):
            raise MappingError("rgb: channels must be 0..255")
        out.rgb = bytes(int(c) for c in pixels)
    if obs.get("depth") is not None:
        depth_size = _image_size("depth", obs["depth"], 0)
        if size and depth_size != size:
            raise MappingError("depth: size differs from rgb")
        size = depth_size
        values = [float(d) for d in _flatten(obs["depth"], 2)]
        if any(not math.isfinite(d) or d < 0 for d in values):
            raise MappingError("depth: values must be finite and >= 0")
        out.depth = _little_endian(array.array("f", values))
    if obs.get("segmentation") is not None:
        seg_size = _image_size("segmentation", obs["segmentation"], 0)
        if size and seg_size != size:
            raise MappingError("segmentation: size differs from the other images")
        size = seg_size
        out.segmentation = _little_endian(array.array("i", [int(i) for i in _flatten(obs["segmentation"], 2)]))
    if size:
        out.width, out.height = size
    for seg_id, (kind, name) in sorted((int(k), v) for k, v in (obs.get("seg_labels") or {}).items()):
        out.labels.add(id=seg_id, type=str(kind), name=str(name))
    out.fov_deg = float(obs.get("fov", 90))
    extrinsics = obs.get("extrinsics")
    if extrinsics is not None:
        flat = [float(v) for v in _flatten(extrinsics, 2)]
        if len(flat) != 16:
            raise MappingError("extrinsics: expected a 4 x 4 matrix")
        out.extrinsics.extend(flat)
    pose = obs.get("pose")
    if pose is not None:
        if len(pose) < 6:
            raise MappingError("pose: expected [x, y, z, roll, pitch, yaw]")
        out.pose.position.x, out.pose.position.y, out.pose.position.z = (float(v) for v in pose[:3])
        out.pose.yaw_deg = math.degrees(float(pose[5])) % 360.0
    out.current_place = obs.get("current_place") or ""
    out.current_building = obs.get("current_building") or ""
    out.accessible_places.extend(obs.get("accessible_places") or [])
    for hand, held in enumerate(obs.get("held_objects") or []):
        if held and held.get("name"):
            out.held_objects.add(hand=hand, name=held["name"], item_id=int(held.get("id") or 0))
    out.cash = float(obs.get("cash", 0))
    out.vehicle = obs.get("current_vehicle") or ""
    when = obs.get("current_time", "")
    out.current_time = when.isoformat() if hasattr(when, "isoformat") else str(when)
    out.steps = int(obs.get("steps", 0))
    status = obs.get("action_status")
    if status is not None:
        if status not in ACTION_STATUSES:
            raise MappingError(f"action_status: expected one of {ACTION_STATUSES}, got {status!r}")
        out.action_status = getattr(pb, status)
    out.action_explanation = obs.get("action_explanation") or ""
    for event in obs.get("events") or []:
        e = out.events.add(speaker=event["speaker"], content=event["content"])
        position = event.get("position") or [0, 0, 0]
        e.position.x, e.position.y, e.position.z = (float(v) for v in position[:3])
        when = event.get("time", "")
        e.time = when.isoformat() if hasattr(when, "isoformat") else str(when)
        e.step = int(event.get("step", out.steps))
    return out


def action_to_dict(action):
    """pb.Action -> ViCo action dict; None (no action) continues the current motion."""
    kind = action.WhichOneof("kind")
    if kind is None:
        return None
    if kind == "move_forward":
        return {"type": "move_forward", "arg1": action.move_forward.distance_m}
    if kind in ("turn_left", "turn_right"):
        return {"type": kind, "arg1": getattr(action, kind).degrees}
    if kind == "enter":
        return {"type": "enter", "arg1": action.enter.place}
    if kind == "exit":
        return {"type": "exit"}
    if kind == "pick":
        return {"type": "pick", "arg1": action.pick.hand, "arg2": action.pick.item}
    if kind == "put":
        return {"type": "put", "arg1": action.put.hand}
    if kind == "converse":
        return {"type": "converse", "arg1": action.converse.message,
                "arg2": action.converse.range_m or 10.0}
    if kind == "wait":
        return {"type": "wait"}
    raise MappingError(f"action: unknown kind {kind}")


def action_from_dict(d, pb):
    """ViCo action dict -> pb.Action (for recording ViCo runs as protocol traffic)."""
    a = pb.Action()
    if d is None:
        return a
    kind = d.get("type")
    if kind == "move_forward":
        a.move_forward.distance_m = float(d["arg1"])
    elif kind in ("turn_left", "turn_right"):
        getattr(a, kind).degrees = float(d["arg1"])
    elif kind == "enter":
        a.enter.place = d["arg1"]
    elif kind == "exit":
        a.exit.SetInParent()
    elif kind == "pick":
        a.pick.hand, a.pick.item = int(d["arg1"]), d["arg2"]
    elif kind == "put":
        a.put.hand = int(d["arg1"])
    elif kind == "converse":
        a.converse.message, a.converse.range_m = d["arg1"], float(d.get("arg2", 10.0))
    elif kind == "wait":
        a.wait.SetInParent()
    else:
        raise MappingError(f"type: unknown action type {kind!r}")
    return a


def character_to_message(profile, pb):
    """ViCo character profile (character generation's JSON) -> pb.Character."""
    c = pb.Character(name=profile["name"])
    c.age = int(profile.get("age", 0))
    for key in ("occupation", "values", "hobbies", "lifestyle", "residence", "group", "appearance"):
        value = profile.get(key, "")
        setattr(c, key, ", ".join(value) if isinstance(value, list) else str(value))
    goal = profile.get("community_goal", "")
    c.community_goal = goal if isinstance(goal, str) else "; ".join(goal)
    c.cash = float(profile.get("cash", 0))
    c.known_places.extend(profile.get("known_places", []))
    c.familiar_agents.extend(profile.get("familiar_agents", []))
    return c
