#!/usr/bin/env python3
"""Validates a Duet plan (BehaviorTree.CPP v4 XML) against the node catalog and runs it.

    python tests/btcpp/check_tree.py PLAN.xml [--expect EXPECT.json] [--model MODEL.xml]

What it does, in order:

1. Parses the plan, reads the custom node IDs and their ports from the document's own
   `<TreeNodesModel>` (with `--model`, that model must also equal the given one, e.g. the
   output of `duet catalog --emit btcpp-model`).
2. Structural checks: every custom node has a `name`, names are unique, every `<SubTree ID>`
   names a tree of the document, no tree reaches itself through SubTrees (BehaviorTree.CPP
   crashes the process on a recursive SubTree, so this is checked before loading).
3. Port checks, which BehaviorTree.CPP cannot do here because `behaviortreepy` cannot declare
   ports: every port attribute is declared in the model, required ports are present, literals
   convert to the declared type, output ports are `{key}`, arms are `arm_x`/`arm_y`, and every
   input `{key}` is written by an output port earlier in a depth-first walk of the tree as
   executed (SubTrees expanded, blackboard scopes followed).
4. Moves the port attributes of the custom nodes into a side table keyed by `name`, loads the
   stripped document with the real BehaviorTree.CPP 4.8.2 embedded in `behaviortreepy`, with
   every custom node registered as a simple action/condition that applies the symbolic world
   semantics of the catalog (see `World`), and ticks it until it is no longer RUNNING.
5. Checks the result is SUCCESS, then the expectations (`{"rests": {"object": "support"}}`:
   where each object ends, `null` for "never moved") and that no arm still holds anything.

Exit status: 0 and one line `ok: ...` on success; 1 and one line per problem otherwise; 2 when
`behaviortreepy` cannot be imported.
"""

import argparse
import json
import math
import os
import sys
import time
import xml.etree.ElementTree as ET

# Model element kinds the harness can register (with the functions of the binding).
LEAF_KINDS = ("Action", "Condition")
MODEL_KINDS = ("Action", "Condition", "Decorator", "Control", "SubTree")
PORT_ELEMENTS = {"input_port": "input", "output_port": "output", "inout_port": "inout"}
KNOWN_TYPES = ("duet::Pose", "double", "std::string")
ARMS = ("arm_x", "arm_y")
# What DetectObject writes to the blackboard: the object whose pose it stands for.
OBJECT_PREFIX = "duet-object:"
QUATERNION_TOLERANCE = 1e-3


class Problems:
    """The problems found, one line each, in order, without repeats."""

    def __init__(self):
        self.lines = []

    def add(self, line):
        if line not in self.lines:
            self.lines.append(line)

    def node(self, name, node_id, port, message):
        where = f"{name} ({node_id})"
        if port is not None:
            where += f" port {port}"
        self.add(f"{where}: {message}")

    def __bool__(self):
        return bool(self.lines)


# --- values -----------------------------------------------------------------------------


def blackboard_key(value, port):
    """The key of a `{key}` value (`{=}` is the port's own name), or None for a literal."""
    if len(value) >= 2 and value.startswith("{") and value.endswith("}"):
        key = value[1:-1].strip()
        return port if key == "=" else key
    return None


def parse_number(text):
    try:
        number = float(text)
    except ValueError:
        return None
    return number if math.isfinite(number) else None


def pose_problem(text):
    """Why `text` is not a `duet::Pose` literal, or None."""
    parts = text.split(";")
    if len(parts) != 7:
        return f"pose literal {text!r} has {len(parts)} fields, expected 7 (x;y;z;qx;qy;qz;qw)"
    numbers = [parse_number(part.strip()) for part in parts]
    if any(number is None for number in numbers):
        return f"pose literal {text!r} has a field that is not a finite number"
    norm = math.sqrt(sum(q * q for q in numbers[3:]))
    if abs(norm - 1.0) > QUATERNION_TOLERANCE:
        return f"pose literal {text!r}: quaternion norm {norm:.6g} is not 1 (tolerance {QUATERNION_TOLERANCE})"
    return None


def literal_problem(port_type, text):
    """Why the literal `text` does not convert to `port_type`, or None."""
    if port_type == "duet::Pose":
        return pose_problem(text)
    if port_type == "double":
        if parse_number(text.strip()) is None:
            return f"{text!r} is not a finite number (type double)"
        return None
    return None


def unity_members(name):
    """The members of a unity name `a+b`, or [] for a plain object name."""
    return [member for member in name.split("+") if member] if "+" in name else []


# --- the document -------------------------------------------------------------------------


def children(element):
    """The child elements, comments left out."""
    return [child for child in element if isinstance(child.tag, str)]


def descendants(element, tag=None):
    """The element and everything under it, comments left out."""
    return [e for e in element.iter(tag) if isinstance(e.tag, str)]


class Port:
    def __init__(self, name, direction, port_type, default):
        self.name = name
        self.direction = direction
        self.type = port_type
        self.default = default

    def signature(self):
        return (self.name, self.direction, self.type, self.default)


class Model:
    """The `<TreeNodesModel>`: kind and ports by node ID."""

    def __init__(self):
        self.kinds = {}
        self.ports = {}

    @staticmethod
    def read(element, problems, origin):
        model = Model()
        for entry in children(element):
            node_id = entry.get("ID")
            if entry.tag not in MODEL_KINDS or not node_id:
                problems.add(f"{origin}: unexpected <{entry.tag}> in <TreeNodesModel>")
                continue
            if node_id in model.kinds:
                problems.add(f"{origin}: node {node_id} is declared twice in <TreeNodesModel>")
                continue
            ports = {}
            for port in children(entry):
                direction = PORT_ELEMENTS.get(port.tag)
                name = port.get("name")
                if direction is None or not name:
                    problems.add(f"{origin}: {node_id}: unexpected <{port.tag}> in the model")
                    continue
                if name in ports:
                    problems.add(f"{origin}: {node_id}: port {name} is declared twice")
                ports[name] = Port(name, direction, port.get("type", ""), port.get("default"))
            model.kinds[node_id] = entry.tag
            model.ports[node_id] = ports
        return model

    def custom_ids(self):
        """The custom nodes: every model entry except SubTree declarations."""
        return [node_id for node_id, kind in self.kinds.items() if kind != "SubTree"]

    def signature(self):
        return {
            node_id: (kind, sorted(p.signature() for p in self.ports[node_id].values()))
            for node_id, kind in self.kinds.items()
        }


def check_model(model, problems):
    for node_id in model.custom_ids():
        kind = model.kinds[node_id]
        if kind not in LEAF_KINDS:
            problems.add(f"model: {node_id} is a {kind}; the harness can only run Action and Condition nodes")
        if node_id not in SEMANTICS:
            problems.add(f"model: custom node {node_id} has no semantics in the harness (update check_tree.py)")
        for port in model.ports[node_id].values():
            if port.type not in KNOWN_TYPES:
                problems.add(f"model: {node_id} port {port.name}: unknown type {port.type!r}")
            elif port.default is not None:
                why = literal_problem(port.type, port.default)
                if why:
                    problems.add(f"model: {node_id} port {port.name}: default {why}")


def compare_models(document, reference, problems):
    have, want = document.signature(), reference.signature()
    for node_id in sorted(set(have) | set(want)):
        if node_id not in have:
            problems.add(f"model: {node_id} is in --model but not in the document's <TreeNodesModel>")
        elif node_id not in want:
            problems.add(f"model: {node_id} is in the document's <TreeNodesModel> but not in --model")
        elif have[node_id] != want[node_id]:
            problems.add(f"model: {node_id} differs between the document's <TreeNodesModel> and --model")


def is_port_attribute(attribute):
    """Attributes that are ports; `name` and BT.CPP's own `_...` attributes are not."""
    return attribute != "name" and not attribute.startswith("_")


# --- the walk of the tree as executed -------------------------------------------------------


class Scope:
    """A blackboard of the executed tree: resolves a key to the blackboard entry it names."""

    counter = 0

    def __init__(self, parent=None, remap=None, autoremap=False):
        Scope.counter += 1
        self.id = Scope.counter
        self.parent = parent
        self.remap = remap or {}
        self.autoremap = autoremap

    def resolve(self, key):
        if key.startswith("@"):
            scope = self
            while scope.parent is not None:
                scope = scope.parent
            return (scope.id, key[1:])
        if key in self.remap and self.parent is not None:
            target = self.remap[key]
            if target is None:  # remapped to a literal: an entry of this scope, preset
                return (self.id, key)
            return self.parent.resolve(target)
        if self.autoremap and self.parent is not None and not key.startswith("_"):
            return self.parent.resolve(key)
        return (self.id, key)


class Walk:
    """Depth-first walk of the tree as executed: checks that keys are written before read."""

    def __init__(self, trees, model, problems):
        self.trees = trees
        self.model = model
        self.problems = problems
        self.written = set()
        self.nodes = 0

    def run(self, main):
        self.visit_tree(main, Scope(), [main])

    def visit_tree(self, tree_id, scope, stack):
        root = self.trees[tree_id]
        for child in children(root):
            self.visit(child, scope, stack)

    def visit(self, element, scope, stack):
        self.nodes += 1
        tag = element.tag
        if tag == "SubTree":
            tree_id = element.get("ID")
            if tree_id not in self.trees or tree_id in stack:
                return  # reported by the structural checks
            remap = {}
            for attribute, value in element.attrib.items():
                if attribute in ("ID", "name") or attribute.startswith("_"):
                    continue
                key = blackboard_key(value, attribute)
                remap[attribute] = key
            child = Scope(scope, remap, element.get("_autoremap", "false").lower() == "true")
            for attribute, key in remap.items():
                if key is None:
                    self.written.add(child.resolve(attribute))
            self.visit_tree(tree_id, child, stack + [tree_id])
            return
        if tag in self.model.ports and self.model.kinds[tag] != "SubTree":
            self.custom(element, scope)
        elif tag == "SetBlackboard":
            key = element.get("output_key", "")
            key = blackboard_key(key, "output_key") or key
            if key:
                self.written.add(scope.resolve(key))
        for child in children(element):
            self.visit(child, scope, stack)

    def custom(self, element, scope):
        ports = self.model.ports[element.tag]
        name = element.get("name", element.tag)
        outputs = []
        for attribute, value in element.attrib.items():
            port = ports.get(attribute)
            if port is None or not is_port_attribute(attribute):
                continue
            key = blackboard_key(value, attribute)
            if key is None:
                continue
            if port.direction in ("input", "inout"):
                if scope.resolve(key) not in self.written:
                    self.problems.node(
                        name, element.tag, attribute,
                        f"reads {{{key}}}, which no output port writes earlier in the executed tree",
                    )
            if port.direction in ("output", "inout"):
                outputs.append(key)
        for key in outputs:
            self.written.add(scope.resolve(key))


# --- the symbolic world ---------------------------------------------------------------------


class World:
    """Where the arms are, what they hold, where each object rests (the catalog's semantics)."""

    def __init__(self, objects):
        self.objects = set(objects)
        self.arm_at = {arm: None for arm in ARMS}
        self.holding = {arm: None for arm in ARMS}
        self.location = {name: None for name in self.objects}

    def place(self, thing, onto):
        """`thing` is brought onto `onto`; a unity's members come along, keeping how they rest
        on one another (a member resting on another member stays there)."""
        self.location[thing] = onto
        members = unity_members(thing)
        for member in members:
            if self.location.get(member) not in members:
                self.location[member] = onto


class Run:
    """The callbacks of the custom nodes: the side table of ports and the world."""

    def __init__(self, table, model, world, max_leaf_ticks):
        self.table = table
        self.model = model
        self.world = world
        self.max_leaf_ticks = max_leaf_ticks
        self.leaf_ticks = 0
        self.tick_leaves = 0
        self.last_failure = None
        self.errors = []

    def callback(self, node_id, bt):
        def tick(node):
            self.leaf_ticks += 1
            self.tick_leaves += 1
            name = node.name()
            if self.leaf_ticks > self.max_leaf_ticks:
                # An exception would only turn into FAILURE inside the binding; stop here.
                print(f"error: more than {self.max_leaf_ticks} leaf ticks (last: {name} ({node_id})): "
                      "the tree does not terminate", flush=True)
                os._exit(1)
            try:
                ok, why = SEMANTICS[node_id](Ports(self, node_id, name, node), self.world)
            except PortError as error:
                ok, why = False, str(error)
            except Exception as error:  # a bug of the harness: report, never hide as FAILURE
                self.errors.append(f"{name} ({node_id}): harness error: {type(error).__name__}: {error}")
                ok, why = False, "harness error"
            if ok:
                return bt.NodeStatus.SUCCESS
            self.last_failure = f"{name} ({node_id}): {why}"
            return bt.NodeStatus.FAILURE

        return tick


class PortError(Exception):
    pass


class Ports:
    """The ports of one ticking node, read from the side table and the real blackboard."""

    def __init__(self, run, node_id, name, node):
        self.run = run
        self.node = node
        self.attributes = run.table.get(name, {})
        self.declared = run.model.ports[node_id]

    def raw(self, port):
        if port in self.attributes:
            return self.attributes[port]
        declared = self.declared.get(port)
        if declared is not None and declared.default is not None:
            return declared.default
        raise PortError(f"port {port} has no value")

    def get(self, port):
        """A string port's value (a `{key}` is read from the blackboard)."""
        value = self.raw(port)
        key = blackboard_key(value, port)
        if key is None:
            return value
        try:
            return self.node.config().blackboard.get_string(key)
        except Exception:
            raise PortError(f"port {port}: blackboard key {{{key}}} is not set")

    def place(self, port):
        """What a pose port stands for: the object whose pose a DetectObject wrote to its
        key, else the pose itself (`pose(...)`)."""
        value = self.get(port)
        if value.startswith(OBJECT_PREFIX):
            return value[len(OBJECT_PREFIX):]
        return f"pose({value})"

    def write_object(self, port, name):
        key = blackboard_key(self.raw(port), port)
        if key is None:
            raise PortError(f"output port {port} is not a {{key}}")
        self.node.config().blackboard.set_string(key, OBJECT_PREFIX + name)


def holds(world, arm, thing):
    return world.holding.get(arm) == thing


def detect_object(ports, world):
    ports.write_object("pose", ports.get("object"))
    return True, ""


def at_pose(ports, world):
    arm, place = ports.get("arm"), ports.place("target")
    return world.arm_at.get(arm) == place, f"{arm} is at {world.arm_at.get(arm)}, not at {place}"


def execute_trajectory(ports, world):
    arm, place = ports.get("arm"), ports.place("target")
    world.arm_at[arm] = place
    held = world.holding.get(arm)
    if held is not None:
        world.place(held, place)
    return True, ""


def grasp(ports, world):
    arm, thing = ports.get("arm"), ports.get("object")
    if world.arm_at.get(arm) != thing:
        return False, f"{arm} is at {world.arm_at.get(arm)}, not at {thing}"
    world.holding[arm] = thing
    return True, ""


def release(ports, world):
    arm, thing = ports.get("arm"), ports.get("object")
    if not holds(world, arm, thing):
        return False, f"{arm} holds {world.holding.get(arm)}, not {thing}"
    world.holding[arm] = None
    return True, ""


def keep_grasp(ports, world):
    arm, thing = ports.get("arm"), ports.get("object")
    return holds(world, arm, thing), f"{arm} holds {world.holding.get(arm)}, not {thing}"


def object_at(ports, world):
    thing, reference = ports.get("object"), ports.get("reference")
    where = world.location.get(thing)
    return where == reference, f"{thing} is at {where}, not at {reference}"


def exec_coordinated_trajectory(ports, world):
    arm_a, arm_b = ports.get("arm_a"), ports.get("arm_b")
    thing, place = ports.get("object"), ports.place("target")
    accepted = {thing} | set(unity_members(thing))
    for arm in (arm_a, arm_b):
        if world.holding.get(arm) not in accepted:
            return False, f"{arm} holds {world.holding.get(arm)}, not {thing}"
    world.place(thing, place)
    for arm in (arm_a, arm_b):
        world.arm_at[arm] = place
    return True, ""


def motion_pattern(ports, world):
    arm, thing = ports.get("arm"), ports.get("object")
    ports.get("pattern")
    ports.get("reference")
    return holds(world, arm, thing), f"{arm} holds {world.holding.get(arm)}, not {thing}"


SEMANTICS = {
    "DetectObject": detect_object,
    "AtPose": at_pose,
    "ExecuteTrajectory": execute_trajectory,
    "Grasp": grasp,
    "Release": release,
    "KeepGrasp": keep_grasp,
    "ObjectAt": object_at,
    "ExecCoordinatedTrajectory": exec_coordinated_trajectory,
    "MotionPattern": motion_pattern,
}


# --- the checks -------------------------------------------------------------------------------


def find_cycle(trees):
    """A SubTree cycle as a list of tree IDs, or None."""
    edges = {
        tree_id: [e.get("ID") for e in descendants(root, "SubTree") if e.get("ID") in trees]
        for tree_id, root in trees.items()
    }
    state = {}

    def visit(tree_id, path):
        state[tree_id] = "open"
        for child in edges[tree_id]:
            if state.get(child) == "open":
                return path[path.index(child):] + [child]
            if child not in state:
                cycle = visit(child, path + [child])
                if cycle:
                    return cycle
        state[tree_id] = "done"
        return None

    for tree_id in trees:
        if tree_id not in state:
            cycle = visit(tree_id, [tree_id])
            if cycle:
                return cycle
    return None


def check_structure(document, problems):
    """Finds the trees, the model and the custom nodes; checks names, SubTrees and recursion.
    Returns (trees, model, main) or None when the document cannot be checked further."""
    root = document.getroot()
    if root.tag != "root":
        problems.add(f"document: the root element is <{root.tag}>, expected <root>")
        return None
    if root.get("BTCPP_format") != "4":
        problems.add(f"document: BTCPP_format is {root.get('BTCPP_format')!r}, expected \"4\"")
    models = root.findall("TreeNodesModel")
    if len(models) != 1:
        problems.add(f"document: {len(models)} <TreeNodesModel> elements, expected 1")
        return None
    model = Model.read(models[0], problems, "model")
    check_model(model, problems)

    trees = {}
    for tree in root.findall("BehaviorTree"):
        tree_id = tree.get("ID")
        if not tree_id:
            problems.add("document: a <BehaviorTree> has no ID")
        elif tree_id in trees:
            problems.add(f"document: two <BehaviorTree ID=\"{tree_id}\">")
        else:
            trees[tree_id] = tree
            if len(children(tree)) != 1:
                problems.add(f"tree {tree_id}: {len(children(tree))} root nodes, expected 1")
    main = root.get("main_tree_to_execute")
    if main is None:
        problems.add("document: no main_tree_to_execute attribute")
    elif main not in trees:
        problems.add(f"document: main_tree_to_execute {main!r} is not a <BehaviorTree> of the document")

    custom = set(model.custom_ids())
    seen = {}
    for tree_id, tree in trees.items():
        for element in descendants(tree):
            if element is tree:
                continue
            name = element.get("name")
            if element.tag in custom and not name:
                problems.add(f"tree {tree_id}: a {element.tag} node has no name attribute")
            if name:
                if name in seen:
                    problems.add(f"{name}: the name is used by two nodes ({seen[name]} and {element.tag} in tree {tree_id})")
                else:
                    seen[name] = f"{element.tag} in tree {tree_id}"
            if element.tag == "SubTree" and element.get("ID") not in trees:
                problems.add(f"{name or 'SubTree'}: SubTree ID {element.get('ID')!r} is not a <BehaviorTree> of the document")
    cycle = find_cycle(trees)
    if cycle:
        problems.add("document: recursive SubTree " + " -> ".join(cycle))
    if problems:
        return None
    return trees, model, main


def check_ports(trees, model, problems):
    """The harness's port checks on every custom node of the document; returns the side table
    (name -> port attributes) and the object names seen."""
    table = {}
    objects = set()
    custom = set(model.custom_ids())
    for tree in trees.values():
        for element in descendants(tree):
            if element.tag not in custom:
                continue
            name, node_id = element.get("name"), element.tag
            declared = model.ports[node_id]
            attributes = {k: v for k, v in element.attrib.items() if is_port_attribute(k)}
            table[name] = attributes
            for attribute, value in attributes.items():
                port = declared.get(attribute)
                if port is None:
                    problems.node(name, node_id, attribute, f"not a port of {node_id} in the model")
                    continue
                key = blackboard_key(value, attribute)
                if port.direction in ("output", "inout") and key is None:
                    problems.node(name, node_id, attribute, f"output port bound to the literal {value!r}, expected {{key}}")
                    continue
                if key is not None:
                    if not key or any(c.isspace() for c in key):
                        problems.node(name, node_id, attribute, f"bad blackboard key {value!r}")
                    continue
                why = literal_problem(port.type, value)
                if why:
                    problems.node(name, node_id, attribute, why)
                if attribute == "arm" or attribute.startswith("arm_"):
                    if value not in ARMS:
                        problems.node(name, node_id, attribute, f"{value!r} is not an arm ({' or '.join(ARMS)})")
                if attribute in ("object", "reference"):
                    objects.add(value)
                    objects.update(unity_members(value))
            for port in declared.values():
                if port.default is None and port.name not in attributes:
                    problems.node(name, node_id, port.name, "required port is missing")
            if node_id == "ExecCoordinatedTrajectory":
                if attributes.get("arm_a") is not None and attributes.get("arm_a") == attributes.get("arm_b"):
                    problems.node(name, node_id, "arm_b", "arm_a and arm_b are the same arm")
    return table, objects


def strip(document, model):
    """The document as text with the custom nodes' port attributes removed."""
    custom = set(model.custom_ids())
    for element in descendants(document.getroot()):
        if element.tag in custom:
            for attribute in [k for k in element.attrib if is_port_attribute(k)]:
                del element.attrib[attribute]
    return ET.tostring(document.getroot(), encoding="unicode")


def parse(path):
    """The document, comments kept (so that BehaviorTree.CPP's line numbers stay those of the
    plan as long as no start tag spans several lines), and the text before `<root` (the XML
    declaration: tinyxml2 does not count leading blank lines, so keep it verbatim)."""
    with open(path, encoding="utf-8") as file:
        text = file.read()
    parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True))
    parser.feed(text)
    document = ET.ElementTree(parser.close())
    start = text.find("<root")
    return document, text[:start] if start >= 0 else ""


def read_expectations(path, problems):
    try:
        with open(path, encoding="utf-8") as file:
            expect = json.load(file)
    except (OSError, ValueError) as error:
        problems.add(f"expect: cannot read {path}: {error}")
        return None
    if not isinstance(expect, dict) or not isinstance(expect.get("rests", {}), dict):
        problems.add(f"expect: {path}: expected {{\"rests\": {{\"object\": \"support\", ...}}}}")
        return None
    return expect


class Arguments(argparse.ArgumentParser):
    """Usage errors exit 1: exit 2 means only "behaviortreepy is missing"."""

    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"error: {message}")
        sys.exit(1)


def main(argv):
    parser = Arguments(description=__doc__.split("\n\n")[0])
    parser.add_argument("plan", help="the plan, BehaviorTree.CPP v4 XML")
    parser.add_argument("--expect", help='JSON: {"rests": {"object": "support", ...}}')
    parser.add_argument("--model", help="a <TreeNodesModel> document the plan's model must equal "
                        "(e.g. from `duet catalog --emit btcpp-model`)")
    parser.add_argument("--max-ticks", type=int, default=10000, help="root ticks before giving up")
    parser.add_argument("--max-leaf-ticks", type=int, default=100000,
                        help="custom node ticks before giving up")
    args = parser.parse_args(argv)

    try:
        import behaviortreepy as bt
    except ImportError as error:
        print(f"error: cannot import the Python package behaviortreepy ({error}); install it into "
              f"this interpreter ({sys.executable}): pip install behaviortreepy==0.1.4")
        return 2

    problems = Problems()

    def finish():
        for line in problems.lines:
            print(line)
        return 1

    try:
        document, prolog = parse(args.plan)
    except (OSError, UnicodeDecodeError, ET.ParseError) as error:
        problems.add(f"document: cannot parse {args.plan}: {error}")
        return finish()
    expect = read_expectations(args.expect, problems) if args.expect else None

    structure = check_structure(document, problems)
    if structure is None:
        return finish()
    trees, model, main_tree = structure
    if args.model:
        try:
            reference = ET.parse(args.model).getroot()
        except (OSError, ET.ParseError) as error:
            problems.add(f"model: cannot parse {args.model}: {error}")
            return finish()
        element = reference if reference.tag == "TreeNodesModel" else reference.find("TreeNodesModel")
        if element is None:
            problems.add(f"model: {args.model} has no <TreeNodesModel>")
            return finish()
        compare_models(model, Model.read(element, problems, "--model"), problems)

    table, objects = check_ports(trees, model, problems)
    walk = Walk(trees, model, problems)
    walk.run(main_tree)

    # Load with the real library even when the ports have problems, to report its errors too.
    stripped = prolog + strip(document, model)
    run = Run(table, model, World(objects), args.max_leaf_ticks)
    factory = bt.BehaviorTreeFactory()
    for node_id in model.custom_ids():
        if model.kinds[node_id] == "Condition":
            factory.register_simple_condition(node_id, run.callback(node_id, bt))
        else:
            factory.register_simple_action(node_id, run.callback(node_id, bt))
    try:
        tree = factory.create_tree_from_text(stripped)
    except Exception as error:
        problems.add(f"btcpp: load: {error}")
        return finish()
    if problems:
        return finish()

    # tick_while_running(), one root tick at a time so that a tree that never ends is caught.
    ticks = 0
    status = bt.NodeStatus.RUNNING
    try:
        while status == bt.NodeStatus.RUNNING:
            if ticks >= args.max_ticks:
                problems.add(f"tick: still RUNNING after {ticks} ticks (last failure: {run.last_failure})")
                return finish()
            run.tick_leaves = 0
            status = tree.tick_exactly_once()
            ticks += 1
            if status == bt.NodeStatus.RUNNING and run.tick_leaves == 0:
                time.sleep(0.001)  # only built-ins waiting on time ran: let time pass
    except Exception as error:
        problems.add(f"btcpp: tick {ticks + 1}: {error}")
        return finish()
    for error in run.errors:
        problems.add(error)
    if status != bt.NodeStatus.SUCCESS:
        problems.add(f"tick: the tree returned {status.name} after {ticks} tick{'s' * (ticks != 1)}; "
                     f"last failing node: {run.last_failure or 'none of the custom nodes'}")
        return finish()

    world = run.world
    rests = (expect or {}).get("rests", {})
    for thing, support in rests.items():
        if thing not in world.objects:
            problems.add(f"expect: {thing} is not an object of the plan")
        elif support == "pose":
            # Put down in the fixed frame (on the untracked table): any pose will do here.
            if not str(world.location.get(thing)).startswith("pose("):
                problems.add(f"expect: {thing} rests on {world.location.get(thing)}, "
                             "expected a pose in the fixed frame")
        elif world.location.get(thing) != support:
            problems.add(f"expect: {thing} rests on {world.location.get(thing)}, expected {support}")
    if expect is not None:
        for arm in ARMS:
            if world.holding[arm] is not None:
                problems.add(f"expect: {arm} still holds {world.holding[arm]}")
    if problems:
        return finish()
    placed = ", ".join(f"{o} on {s}" if s is not None else f"{o} unmoved" for o, s in rests.items())
    print(f"ok: {walk.nodes} nodes, {ticks} tick{'s' * (ticks != 1)}, {run.leaf_ticks} leaf ticks"
          + (f"; {placed}" if placed else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
