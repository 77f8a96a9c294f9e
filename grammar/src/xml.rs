//! BehaviorTree.CPP v4 XML back into a plan: the inverse of `duet_backends::btcpp::emit`, for
//! trees edited in Groot2 or written by hand.
//!
//! It reads what Duet writes: `<root BTCPP_format="4" main_tree_to_execute=…>`, one
//! `<BehaviorTree ID=…>` per tree, the built-ins `Sequence`, `Fallback`, `Parallel`
//! (`success_count`, `failure_count="1"`), `RetryUntilSuccessful` (`num_attempts`, `-1` for
//! no limit), `Timeout` (`msec`), `SubTree ID=… _autoremap="true"`, and the catalog's nodes
//! with a `name` and their ports (`{key}` for a blackboard key). A `<TreeNodesModel>` is
//! skipped (the catalog is the model). Anything else (an unknown node, an unknown port, a
//! remapped subtree) is an error that names the node and its line.

use duet_ir::{Plan, PlanNode, PlanTree, PortValue};
use duet_stdlib::catalog;
use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};

/// How deeply elements may nest.
const MAX_DEPTH: usize = 64;

/// Why an XML document is not a plan Duet can read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct XmlError {
    /// The line (from 1).
    pub line: usize,
    /// The element at fault.
    pub node: String,
    /// What is wrong.
    pub problem: String,
}

impl std::fmt::Display for XmlError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: <{}>: {}", self.line, self.node, self.problem)
    }
}

impl std::error::Error for XmlError {}

/// What an open element will become.
enum Open {
    Root,
    Model,
    Tree {
        id: String,
        root: Option<PlanNode>,
    },
    Sequence(Vec<PlanNode>),
    Fallback(Vec<PlanNode>),
    Parallel {
        success: Option<usize>,
        children: Vec<PlanNode>,
    },
    Retry {
        attempts: Option<u32>,
        child: Option<PlanNode>,
    },
    Timeout {
        msec: u64,
        child: Option<PlanNode>,
    },
}

struct Frame {
    name: String,
    line: usize,
    open: Open,
}

/// Tracks line numbers as the reader moves forward (linear in the document).
struct Lines<'x> {
    text: &'x [u8],
    offset: usize,
    line: usize,
}

impl Lines<'_> {
    fn at(&mut self, position: u64) -> usize {
        let position = usize::try_from(position)
            .unwrap_or(usize::MAX)
            .min(self.text.len());
        if position >= self.offset {
            self.line += self.text[self.offset..position]
                .iter()
                .filter(|b| **b == b'\n')
                .count();
            self.offset = position;
        }
        self.line
    }
}

/// Reads a BehaviorTree.CPP v4 document into a plan (the main tree first); leaves without a
/// `name` get their default names.
pub fn import_xml(xml: &str) -> Result<Plan, XmlError> {
    let mut reader = Reader::from_str(xml);
    let mut lines = Lines {
        text: xml.as_bytes(),
        offset: 0,
        line: 1,
    };
    let mut stack: Vec<Frame> = Vec::new();
    let mut trees: Vec<PlanTree> = Vec::new();
    // The IDs defined so far: a scan of `trees` per tree is quadratic in a large project.
    let mut defined: std::collections::BTreeSet<String> = std::collections::BTreeSet::new();
    let mut main: Option<String> = None;
    let mut seen_root = false;
    // Depth inside a <TreeNodesModel>, which is skipped.
    let mut model_depth = 0usize;
    loop {
        let line = lines.at(reader.buffer_position());
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(problem) => {
                let line = lines.at(reader.error_position());
                return Err(XmlError {
                    line,
                    node: stack
                        .last()
                        .map_or_else(|| "root".into(), |f| f.name.clone()),
                    problem: format!("not well-formed XML: {problem}"),
                });
            }
        };
        let bad = |node: &str, problem: String| XmlError {
            line,
            node: node.to_owned(),
            problem,
        };
        match event {
            Event::Start(_) if model_depth > 0 => model_depth += 1,
            Event::Empty(_) if model_depth > 0 => {}
            Event::End(_) if model_depth > 0 => {
                model_depth -= 1;
                if model_depth == 0 {
                    stack.pop();
                }
            }
            Event::Start(element) => {
                let name = element_name(&element);
                if stack.len() >= MAX_DEPTH {
                    return Err(bad(
                        &name,
                        format!("elements nest more than {MAX_DEPTH} deep"),
                    ));
                }
                let open = open_element(&element, &name, &stack, seen_root, &mut main, line)?;
                if matches!(open, Open::Root) {
                    seen_root = true;
                }
                if matches!(open, Open::Model) {
                    model_depth = 1;
                }
                stack.push(Frame { name, line, open });
            }
            Event::Empty(element) => {
                let name = element_name(&element);
                match stack.last().map(|frame| &frame.open) {
                    None => {
                        if name == "root" {
                            open_element(&element, &name, &stack, seen_root, &mut main, line)?;
                            return Err(bad(&name, "the document has no <BehaviorTree>".into()));
                        }
                        return Err(bad(
                            &name,
                            "the document's root must be <root BTCPP_format=\"4\">".into(),
                        ));
                    }
                    Some(Open::Root) => {
                        if name == "TreeNodesModel" {
                            continue;
                        }
                        return Err(bad(
                            &name,
                            "an empty tree: <root> holds <BehaviorTree ID=…> elements with one node each".into(),
                        ));
                    }
                    Some(_) => {}
                }
                let node = match name.as_str() {
                    "SubTree" => subtree(&element, line)?,
                    "Sequence" | "Fallback" | "Parallel" | "RetryUntilSuccessful" | "Timeout" => {
                        // An empty control node: open and close it at once.
                        let open =
                            open_element(&element, &name, &stack, seen_root, &mut main, line)?;
                        close(Frame {
                            name: name.clone(),
                            line,
                            open,
                        })?
                        .ok_or_else(|| bad(&name, "not a node".into()))?
                    }
                    _ => leaf(&element, &name, line)?,
                };
                add_child(&mut stack, node, line)?;
            }
            Event::End(_) => {
                let Some(frame) = stack.pop() else {
                    return Err(bad("root", "a closing tag without its opening tag".into()));
                };
                match frame.open {
                    Open::Root => {}
                    Open::Model => {}
                    Open::Tree { id, root } => {
                        let Some(root) = root else {
                            return Err(XmlError {
                                line: frame.line,
                                node: "BehaviorTree".into(),
                                problem: format!("tree '{id}' has no node"),
                            });
                        };
                        if !defined.insert(id.clone()) {
                            return Err(XmlError {
                                line: frame.line,
                                node: "BehaviorTree".into(),
                                problem: format!("tree '{id}' is defined twice"),
                            });
                        }
                        trees.push(PlanTree { id, root });
                    }
                    Open::Sequence(_)
                    | Open::Fallback(_)
                    | Open::Parallel { .. }
                    | Open::Retry { .. }
                    | Open::Timeout { .. } => {
                        let frame_line = frame.line;
                        let node = close(frame)?.ok_or_else(|| bad("root", "not a node".into()))?;
                        add_child(&mut stack, node, frame_line)?;
                    }
                }
            }
            Event::Text(text) => {
                if model_depth == 0 && !text.into_inner().trim().is_empty() {
                    return Err(bad(
                        stack.last().map_or("root", |f| f.name.as_str()),
                        "text between elements means nothing in a plan".into(),
                    ));
                }
            }
            Event::CData(_) | Event::GeneralRef(_) => {
                if model_depth == 0 {
                    return Err(bad(
                        stack.last().map_or("root", |f| f.name.as_str()),
                        "text between elements means nothing in a plan".into(),
                    ));
                }
            }
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
            Event::Eof => break,
        }
    }
    if let Some(frame) = stack.last() {
        return Err(XmlError {
            line: frame.line,
            node: frame.name.clone(),
            problem: "the element is never closed".into(),
        });
    }
    if !seen_root {
        return Err(XmlError {
            line: 1,
            node: "root".into(),
            problem: "no <root BTCPP_format=\"4\"> element".into(),
        });
    }
    if trees.is_empty() {
        return Err(XmlError {
            line: 1,
            node: "root".into(),
            problem: "the document has no <BehaviorTree>".into(),
        });
    }
    if let Some(main) = main {
        let Some(index) = trees.iter().position(|tree| tree.id == main) else {
            return Err(XmlError {
                line: 1,
                node: "root".into(),
                problem: format!("main_tree_to_execute names '{main}', which is not defined"),
            });
        };
        let tree = trees.remove(index);
        trees.insert(0, tree);
    }
    let mut plan = Plan { trees };
    plan.name_leaves();
    Ok(plan)
}

fn element_name(element: &BytesStart<'_>) -> String {
    element.name().as_ref().to_owned()
}

/// The attributes of an element, unescaped, in order.
fn attributes(
    element: &BytesStart<'_>,
    name: &str,
    line: usize,
) -> Result<Vec<(String, String)>, XmlError> {
    let mut out = Vec::new();
    for attribute in element.attributes() {
        let attribute = attribute.map_err(|problem| XmlError {
            line,
            node: name.to_owned(),
            problem: format!("a broken attribute: {problem}"),
        })?;
        let key = attribute.key.as_ref().to_owned();
        let value = attribute
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|problem| XmlError {
                line,
                node: name.to_owned(),
                problem: format!("attribute '{key}': {problem}"),
            })?
            .into_owned();
        out.push((key, value));
    }
    Ok(out)
}

/// The attributes of a built-in, each allowed one once, as (name, value) in `allowed` order.
fn builtin_attributes(
    element: &BytesStart<'_>,
    name: &str,
    line: usize,
    allowed: &[&str],
) -> Result<Vec<Option<String>>, XmlError> {
    let mut values: Vec<Option<String>> = vec![None; allowed.len()];
    for (key, value) in attributes(element, name, line)? {
        let Some(index) = allowed.iter().position(|a| *a == key) else {
            let allowed_text = if allowed.is_empty() {
                "none".to_owned()
            } else {
                allowed.join(", ")
            };
            return Err(XmlError {
                line,
                node: name.to_owned(),
                problem: format!(
                    "attribute '{key}' is not supported (Duet's {name} takes: {allowed_text})"
                ),
            });
        };
        values[index] = Some(value);
    }
    Ok(values)
}

fn open_element(
    element: &BytesStart<'_>,
    name: &str,
    stack: &[Frame],
    seen_root: bool,
    main: &mut Option<String>,
    line: usize,
) -> Result<Open, XmlError> {
    let bad = |problem: String| XmlError {
        line,
        node: name.to_owned(),
        problem,
    };
    let parent = stack.last().map(|frame| &frame.open);
    match (parent, name) {
        (None, "root") if !seen_root => {
            let values = builtin_attributes(
                element,
                name,
                line,
                &["BTCPP_format", "main_tree_to_execute"],
            )?;
            if values[0].as_deref() != Some("4") {
                return Err(bad("BTCPP_format must be \"4\"".into()));
            }
            *main = values[1].clone();
            Ok(Open::Root)
        }
        (None, _) => Err(bad(
            "the document's root must be <root BTCPP_format=\"4\">".into()
        )),
        (Some(Open::Root), "BehaviorTree") => {
            let values = builtin_attributes(element, name, line, &["ID"])?;
            let Some(id) = values[0].clone() else {
                return Err(bad("a tree needs its ID".into()));
            };
            Ok(Open::Tree { id, root: None })
        }
        (Some(Open::Root), "TreeNodesModel") => Ok(Open::Model),
        (Some(Open::Root), _) => Err(bad(
            "<root> holds only <BehaviorTree> and <TreeNodesModel> elements".into(),
        )),
        (Some(_), "Sequence") => {
            builtin_attributes(element, name, line, &[])?;
            Ok(Open::Sequence(Vec::new()))
        }
        (Some(_), "Fallback") => {
            builtin_attributes(element, name, line, &[])?;
            Ok(Open::Fallback(Vec::new()))
        }
        (Some(_), "Parallel") => {
            let values =
                builtin_attributes(element, name, line, &["success_count", "failure_count"])?;
            if values[1].as_deref().is_some_and(|count| count != "1") {
                return Err(bad(
                    "failure_count must be 1: a Duet parallel fails when one branch fails".into(),
                ));
            }
            let success = match values[0].as_deref() {
                None | Some("-1") => None,
                Some(count) => Some(count.parse::<usize>().ok().filter(|n| *n > 0).ok_or_else(
                    || {
                        bad(format!(
                            "success_count '{count}' is not a count (from 1, or -1 for all)"
                        ))
                    },
                )?),
            };
            Ok(Open::Parallel {
                success,
                children: Vec::new(),
            })
        }
        (Some(_), "RetryUntilSuccessful") => {
            let values = builtin_attributes(element, name, line, &["num_attempts"])?;
            let attempts = match values[0].as_deref() {
                Some("-1") => None,
                Some(count) => Some(count.parse::<u32>().ok().filter(|n| *n > 0).ok_or_else(
                    || {
                        bad(format!(
                            "num_attempts '{count}' is not a count (from 1, or -1 for no limit)"
                        ))
                    },
                )?),
                None => return Err(bad("num_attempts is needed (-1 for no limit)".into())),
            };
            Ok(Open::Retry {
                attempts,
                child: None,
            })
        }
        (Some(_), "Timeout") => {
            let values = builtin_attributes(element, name, line, &["msec"])?;
            let msec = values[0]
                .as_deref()
                .and_then(|msec| msec.parse::<u64>().ok())
                .ok_or_else(|| bad("msec must be a whole number of milliseconds".into()))?;
            Ok(Open::Timeout { msec, child: None })
        }
        (Some(_), "SubTree") => Err(bad("a SubTree has no children".into())),
        (Some(_), _) => {
            if catalog::node(name).is_some() {
                Err(bad(format!("{name} is a leaf: it has no children")))
            } else {
                Err(unknown(name, line))
            }
        }
    }
}

fn unknown(name: &str, line: usize) -> XmlError {
    XmlError {
        line,
        node: name.to_owned(),
        problem: format!(
            "unknown node '{name}': neither a node of Duet's catalog ({}) nor a built-in Duet uses (Sequence, Fallback, Parallel, RetryUntilSuccessful, Timeout, SubTree)",
            catalog::NODES
                .iter()
                .map(|node| node.id)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn subtree(element: &BytesStart<'_>, line: usize) -> Result<PlanNode, XmlError> {
    let values = builtin_attributes(element, "SubTree", line, &["ID", "_autoremap"])?;
    let Some(id) = values[0].clone() else {
        return Err(XmlError {
            line,
            node: "SubTree".into(),
            problem: "a SubTree needs the ID of the tree it runs".into(),
        });
    };
    if values[1].as_deref() != Some("true") {
        return Err(XmlError {
            line,
            node: "SubTree".into(),
            problem: "Duet's subtrees share the blackboard: _autoremap=\"true\" is needed".into(),
        });
    }
    Ok(PlanNode::SubTree(id))
}

fn leaf(element: &BytesStart<'_>, name: &str, line: usize) -> Result<PlanNode, XmlError> {
    let Some(node) = catalog::node(name) else {
        return Err(unknown(name, line));
    };
    let mut leaf_name = String::new();
    let mut ports = Vec::new();
    for (key, value) in attributes(element, name, line)? {
        if key == "name" {
            leaf_name = value;
            continue;
        }
        if !node.ports.iter().any(|port| port.name == key) {
            return Err(XmlError {
                line,
                node: name.to_owned(),
                problem: format!(
                    "{name} has no port '{key}' (its ports: {})",
                    node.ports
                        .iter()
                        .map(|port| port.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
        let value = match value.strip_prefix('{').and_then(|v| v.strip_suffix('}')) {
            Some(key) => PortValue::Key(key.to_owned()),
            None => PortValue::Literal(value),
        };
        ports.push((key, value));
    }
    Ok(PlanNode::Leaf {
        id: name.to_owned(),
        name: leaf_name,
        ports,
    })
}

/// The node a closed control element makes.
fn close(frame: Frame) -> Result<Option<PlanNode>, XmlError> {
    let needs_child = |child: Option<PlanNode>| {
        child.ok_or_else(|| XmlError {
            line: frame.line,
            node: frame.name.clone(),
            problem: "a decorator needs exactly one child".into(),
        })
    };
    Ok(Some(match frame.open {
        Open::Sequence(children) => PlanNode::Sequence(children),
        Open::Fallback(children) => PlanNode::Fallback(children),
        Open::Parallel { success, children } => PlanNode::Parallel {
            success: success.unwrap_or(children.len()),
            children,
        },
        Open::Retry { attempts, child } => PlanNode::Retry {
            attempts,
            child: Box::new(needs_child(child)?),
        },
        Open::Timeout { msec, child } => PlanNode::Timeout {
            msec,
            child: Box::new(needs_child(child)?),
        },
        Open::Root | Open::Model | Open::Tree { .. } => return Ok(None),
    }))
}

fn add_child(stack: &mut [Frame], node: PlanNode, line: usize) -> Result<(), XmlError> {
    let Some(frame) = stack.last_mut() else {
        return Err(XmlError {
            line,
            node: "root".into(),
            problem: "a node outside any tree".into(),
        });
    };
    match &mut frame.open {
        Open::Sequence(children) | Open::Fallback(children) | Open::Parallel { children, .. } => {
            children.push(node);
            Ok(())
        }
        Open::Tree { root, .. } => put(root, node, line, "BehaviorTree"),
        Open::Retry { child, .. } => put(child, node, line, "RetryUntilSuccessful"),
        Open::Timeout { child, .. } => put(child, node, line, "Timeout"),
        Open::Root | Open::Model => Err(XmlError {
            line,
            node: frame.name.clone(),
            problem: "a node outside any tree".into(),
        }),
    }
}

fn put(
    slot: &mut Option<PlanNode>,
    node: PlanNode,
    line: usize,
    what: &str,
) -> Result<(), XmlError> {
    if slot.is_some() {
        return Err(XmlError {
            line,
            node: what.to_owned(),
            problem: format!("a {what} holds exactly one node"),
        });
    }
    *slot = Some(node);
    Ok(())
}
