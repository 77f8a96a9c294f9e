//! The canonical layout: a syntax tree printed as text, its comments kept.
//!
//! Four spaces per level, one node per line, one blank line between items, at most one blank
//! line between nodes (where the source had one), a call's arguments on one line unless it
//! would pass 100 columns or holds comments, then one argument per line. A comment on its own
//! line stays above the node after it; a comment after a node on the same line stays there;
//! a comment inside a header (say between `tree X` and `{`) moves above the next node. Every
//! decision depends only on the tree and on where comments and blank lines are, so
//! formatting formatted text changes nothing.

use crate::ast::{
    Arg, ArmBlock, Block, Body, Call, Comment, File, Item, Node, NodeKind, Number, Param, PoseLit,
    RoleBlock, Rotation, Span, Value, ValueKind, Word,
};
use crate::parse::quote;

/// Widest line before a call's arguments go one per line.
const WIDTH: usize = 100;

/// Prints `file`, whose text was `source` (`""` for a tree made by the printer).
pub fn format_file(file: &File, source: &str) -> String {
    let mut printer = Printer {
        out: String::new(),
        source,
        comments: &file.comments,
        next: 0,
        last_end: 0,
    };
    printer.file(file);
    printer.out
}

struct Printer<'s> {
    out: String,
    source: &'s str,
    comments: &'s [Comment],
    /// The first comment not yet printed.
    next: usize,
    /// Where the last thing printed ended in the source.
    last_end: usize,
}

enum Child<'a> {
    Node(&'a Node),
    Arm(&'a ArmBlock),
    Role(&'a RoleBlock),
}

impl Child<'_> {
    fn span(&self) -> Span {
        match self {
            Child::Node(node) => node.span,
            Child::Arm(arm) => arm.span,
            Child::Role(role) => role.span,
        }
    }
}

impl Printer<'_> {
    fn indent(&mut self, indent: usize) {
        for _ in 0..indent {
            self.out.push_str("    ");
        }
    }

    /// Whether the source has an empty line between `from` and `to`.
    fn blank_between(&self, from: usize, to: usize) -> bool {
        let Some(gap) = self.source.get(from.min(to)..to) else {
            return false;
        };
        let mut newlines = 0;
        for c in gap.chars().rev() {
            match c {
                '\n' => {
                    newlines += 1;
                    if newlines == 2 {
                        return true;
                    }
                }
                ' ' | '\t' | '\r' => {}
                _ => newlines = 0,
            }
        }
        false
    }

    /// Prints the comments that come before `before`, each on its own line; then an empty line
    /// if the source has one before `before`. `first` is true at the start of a block (never
    /// an empty line there).
    fn leading(&mut self, before: usize, indent: usize, first: bool) {
        let mut first = first;
        while let Some(comment) = self.comments.get(self.next) {
            if comment.span.start >= before {
                break;
            }
            if !first && self.blank_between(self.last_end, comment.span.start) {
                self.out.push('\n');
            }
            self.indent(indent);
            self.out.push_str(&comment.text);
            self.out.push('\n');
            self.last_end = comment.span.end;
            self.next += 1;
            first = false;
        }
        if !first && self.blank_between(self.last_end, before) {
            self.out.push('\n');
        }
    }

    /// Prints a comment that follows `after` on the same source line (and comes before
    /// `limit`) at the end of the current line.
    fn trailing(&mut self, after: usize, limit: usize) {
        if let Some(comment) = self.comments.get(self.next)
            && comment.span.start >= after
            && comment.span.start < limit
            && self
                .source
                .get(after..comment.span.start)
                .is_some_and(|gap| !gap.contains('\n'))
        {
            self.out.push(' ');
            self.out.push_str(&comment.text);
            self.last_end = comment.span.end;
            self.next += 1;
        }
    }

    fn file(&mut self, file: &File) {
        for (index, item) in file.items.iter().enumerate() {
            let span = item.span();
            if index > 0 {
                self.out.push('\n');
            }
            // Between items there is always one empty line; comments keep theirs.
            self.leading(span.start, 0, true);
            self.item(item);
            self.last_end = span.end;
            self.trailing(span.end, usize::MAX);
            self.out.push('\n');
        }
        // Comments after the last item.
        let mut first = true;
        while let Some(comment) = self.comments.get(self.next) {
            if (!first || !file.items.is_empty())
                && self.blank_between(self.last_end, comment.span.start)
            {
                self.out.push('\n');
            }
            self.out.push_str(&comment.text);
            self.out.push('\n');
            self.last_end = comment.span.end;
            self.next += 1;
            first = false;
        }
    }

    fn item(&mut self, item: &Item) {
        match item {
            Item::Import(import) => {
                self.out.push_str("import ");
                self.out.push_str(&quote(&import.path.text));
            }
            Item::Objects(objects) => {
                self.out.push_str("objects ");
                let names: Vec<String> = objects.names.iter().map(word).collect();
                self.out.push_str(&names.join(", "));
            }
            Item::Tree(tree) => {
                self.out.push_str("tree ");
                self.out.push_str(&tree.name.text);
                if let Some(params) = &tree.params {
                    self.out.push('(');
                    let params: Vec<String> = params.iter().map(param).collect();
                    self.out.push_str(&params.join(", "));
                    self.out.push(')');
                }
                if let Some(id) = &tree.id {
                    self.out.push_str(" as ");
                    self.out.push_str(&word(id));
                }
                match &tree.body {
                    Body::Block(block) => {
                        self.out.push(' ');
                        self.block(block, 0);
                    }
                    Body::Node(node) => {
                        self.out.push_str(" = ");
                        self.node(node, 0);
                    }
                }
            }
        }
    }

    fn block(&mut self, block: &Block, indent: usize) {
        let children: Vec<Child<'_>> = block.nodes.iter().map(Child::Node).collect();
        self.braced(&children, block.span, indent);
    }

    /// `{`, the children one per line, `}`.
    fn braced(&mut self, children: &[Child<'_>], braces: Span, indent: usize) {
        let open = braces.start + 1;
        let close = braces.end.saturating_sub(1).max(open);
        let has_comments = self
            .comments
            .get(self.next)
            .is_some_and(|comment| comment.span.start < close);
        if children.is_empty() && !has_comments {
            self.out.push_str("{}");
            self.last_end = braces.end;
            return;
        }
        self.out.push('{');
        self.last_end = open;
        let first_start = children.first().map_or(close, |child| child.span().start);
        self.trailing(open, first_start);
        self.out.push('\n');
        for (index, child) in children.iter().enumerate() {
            let span = child.span();
            self.leading(span.start, indent + 1, index == 0);
            self.indent(indent + 1);
            match child {
                Child::Node(node) => self.node(node, indent + 1),
                Child::Arm(arm) => {
                    self.out.push_str(&arm.arm.text);
                    self.out.push(' ');
                    self.block(&arm.body, indent + 1);
                }
                Child::Role(role) => {
                    self.out.push_str(role.role.as_str());
                    self.out.push(' ');
                    self.out.push_str(&role.arm.text);
                    self.out.push(' ');
                    self.block(&role.body, indent + 1);
                }
            }
            self.last_end = span.end;
            let limit = children
                .get(index + 1)
                .map_or(close, |next| next.span().start);
            self.trailing(span.end, limit);
            self.out.push('\n');
        }
        self.leading(close, indent + 1, children.is_empty());
        self.indent(indent);
        self.out.push('}');
        self.last_end = braces.end;
    }

    fn node(&mut self, node: &Node, indent: usize) {
        match &node.kind {
            NodeKind::Sequence(block) => {
                self.out.push_str("sequence ");
                self.block(block, indent);
            }
            NodeKind::Fallback(block) => {
                self.out.push_str("fallback ");
                self.block(block, indent);
            }
            NodeKind::Parallel { success, body } => {
                match success {
                    Some(count) => {
                        self.out
                            .push_str(&format!("parallel(success: {}) ", count.text));
                    }
                    None => self.out.push_str("parallel "),
                }
                self.block(body, indent);
            }
            NodeKind::Retry { attempts, body } => {
                match attempts {
                    Some(count) => self.out.push_str(&format!("retry {} ", count.text)),
                    None => self.out.push_str("retry forever "),
                }
                self.block(body, indent);
            }
            NodeKind::Timeout { amount, unit, body } => {
                self.out
                    .push_str(&format!("timeout {} {} ", amount.text, unit.text));
                self.block(body, indent);
            }
            NodeKind::Run(tree) => {
                self.out.push_str("run ");
                self.out.push_str(&tree.text);
            }
            NodeKind::OneArm { arm, body } => {
                self.out.push_str(&format!("one_arm {} ", arm.text));
                self.block(body, indent);
            }
            NodeKind::Synchronous(block) => {
                self.out.push_str("synchronous ");
                self.block(block, indent);
            }
            NodeKind::Uncoordinated { branches, braces } => {
                self.out.push_str("uncoordinated ");
                let children: Vec<Child<'_>> = branches.iter().map(Child::Arm).collect();
                self.braced(&children, *braces, indent);
            }
            NodeKind::Sequential { roles, braces } => {
                self.out.push_str("sequential ");
                let children: Vec<Child<'_>> = roles.iter().map(Child::Role).collect();
                self.braced(&children, *braces, indent);
            }
            NodeKind::Handover {
                object,
                from,
                to,
                body,
            } => {
                self.out.push_str(&format!(
                    "handover {} from {} to {} ",
                    word(object),
                    from.text,
                    to.text
                ));
                self.block(body, indent);
            }
            NodeKind::Call(call) => self.call(call, indent),
        }
    }

    fn call(&mut self, call: &Call, indent: usize) {
        let args: Vec<String> = call.args.iter().map(arg).collect();
        let label = call
            .label
            .as_ref()
            .map(|label| format!(" as {}", word(label)))
            .unwrap_or_default();
        let one_line = format!("{}({}){label}", call.name.text, args.join(", "));
        let close = call.parens.end.saturating_sub(1);
        let commented = self.comments.get(self.next).is_some_and(|comment| {
            comment.span.start < close && comment.span.end > call.parens.start
        });
        if !commented && indent * 4 + one_line.chars().count() <= WIDTH || call.args.is_empty() {
            self.out.push_str(&one_line);
            return;
        }
        self.out.push_str(&call.name.text);
        self.out.push('(');
        self.last_end = call.parens.start + 1;
        let first_start = call.args.first().map_or(close, |a| a.span.start);
        self.trailing(call.parens.start + 1, first_start);
        self.out.push('\n');
        for (index, (written, text)) in call.args.iter().zip(&args).enumerate() {
            self.leading(written.span.start, indent + 1, index == 0);
            self.indent(indent + 1);
            self.out.push_str(text);
            self.out.push(',');
            self.last_end = written.span.end;
            let limit = call
                .args
                .get(index + 1)
                .map_or(close, |next| next.span.start);
            self.trailing(written.span.end, limit);
            self.out.push('\n');
        }
        self.leading(close, indent + 1, false);
        self.indent(indent);
        self.out.push(')');
        self.out.push_str(&label);
    }
}

fn param(param: &Param) -> String {
    format!("{}: {}", param.name.text, param.ty.text)
}

fn arg(arg: &Arg) -> String {
    format!("{}: {}", arg.name.text, value(&arg.value))
}

/// A word as written: bare or quoted.
fn word(word: &Word) -> String {
    if word.quoted {
        quote(&word.text)
    } else {
        word.text.clone()
    }
}

fn numbers(numbers: &[Number]) -> String {
    numbers
        .iter()
        .map(|n| n.text.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// A value in the canonical layout.
pub fn value(value: &Value) -> String {
    match &value.kind {
        ValueKind::Ident(text) => text.clone(),
        ValueKind::Str(text) => quote(text),
        ValueKind::Key { name, quoted } => {
            if *quoted {
                format!("{{{}}}", quote(name))
            } else {
                format!("{{{name}}}")
            }
        }
        ValueKind::Param(name) => format!("${name}"),
        ValueKind::Quantity { number, unit } => match unit {
            Some(unit) => format!("{} {}", number.text, unit.text),
            None => number.text.clone(),
        },
        ValueKind::Pose(PoseLit::Identity) => "identity".into(),
        ValueKind::Pose(PoseLit::Parts {
            translation,
            rotation,
        }) => {
            let mut parts = Vec::new();
            if let Some(translation) = translation {
                parts.push(format!(
                    "({}) {}",
                    numbers(&translation.xyz),
                    translation.unit.text
                ));
            }
            match rotation {
                Some(Rotation::Rpy { angles, unit }) => {
                    parts.push(format!("rpy({}) {}", numbers(angles), unit.text));
                }
                Some(Rotation::Quat(q)) => parts.push(format!("quat({})", numbers(q))),
                Some(Rotation::Axis { axis, angle, unit }) => parts.push(format!(
                    "axis({}) {} {}",
                    numbers(axis),
                    angle.text,
                    unit.text
                )),
                None => {}
            }
            parts.join(" ")
        }
    }
}
