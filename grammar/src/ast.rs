//! The typed syntax tree of one Duet source file, with byte spans.
//!
//! It keeps what was written (`10 mm` stays a number and a unit, a quoted object name stays
//! quoted) so that the formatter can print it back in the canonical layout without changing
//! its meaning; names are resolved and values typed only by the checker. Spans are byte
//! offsets into the file's text; comments sit beside the items, in source order.

/// A range of bytes in a source file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Span {
    /// The span from `start` to `end`.
    pub fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }

    /// As a range, for codespan-reporting labels.
    pub fn range(self) -> std::ops::Range<usize> {
        self.start..self.end
    }
}

/// A name as written, with its place.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ident {
    /// The name.
    pub text: String,
    /// Where it is.
    pub span: Span,
}

/// A word that may be bare (`pan`) or quoted (`"cover+pan"`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Word {
    /// Its text, escapes replaced.
    pub text: String,
    /// Whether it was written in quotes.
    pub quoted: bool,
    /// Where it is.
    pub span: Span,
}

/// A number as written (`-0.5`, `1e3`), with its place.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Number {
    /// The digits as written.
    pub text: String,
    /// Where it is.
    pub span: Span,
}

/// A comment, `//` included.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Comment {
    /// Its text from `//` to the end of the line (trailing spaces removed).
    pub text: String,
    /// Where it is.
    pub span: Span,
}

/// A source file.
#[derive(Debug, Clone, PartialEq)]
pub struct File {
    /// Its items, in order.
    pub items: Vec<Item>,
    /// Its comments, in order.
    pub comments: Vec<Comment>,
}

/// A top-level item.
#[derive(Debug, Clone, PartialEq)]
// A file holds a handful of items, read once: boxing its trees would buy nothing.
#[allow(clippy::large_enum_variant)]
pub enum Item {
    /// `import "file.duet"`.
    Import(Import),
    /// `objects pan, cover`.
    Objects(Objects),
    /// `tree …`.
    Tree(Tree),
}

impl Item {
    /// Where the item is.
    pub fn span(&self) -> Span {
        match self {
            Item::Import(import) => import.span,
            Item::Objects(objects) => objects.span,
            Item::Tree(tree) => tree.span,
        }
    }
}

/// `import "file.duet"`.
#[derive(Debug, Clone, PartialEq)]
pub struct Import {
    /// The path as written.
    pub path: Word,
    /// The whole item.
    pub span: Span,
}

/// `objects pan, cooker, cover`.
#[derive(Debug, Clone, PartialEq)]
pub struct Objects {
    /// The objects.
    pub names: Vec<Word>,
    /// The whole item.
    pub span: Span,
}

/// A tree of the plan (`params` is `None`) or a subtree definition.
#[derive(Debug, Clone, PartialEq)]
pub struct Tree {
    /// Its name.
    pub name: Ident,
    /// Its parameters, if it is a definition (`tree reach(…)`; `Some(vec![])` for `tree f()`).
    pub params: Option<Vec<Param>>,
    /// `as "Unit 1"`: its ID in the plan (and the XML) when that is not its name.
    pub id: Option<Word>,
    /// Its body.
    pub body: Body,
    /// The whole item.
    pub span: Span,
}

/// The body of a tree.
#[derive(Debug, Clone, PartialEq)]
pub enum Body {
    /// `{ … }`: a sequence.
    Block(Block),
    /// `= node`.
    Node(Node),
}

/// A parameter of a subtree definition: `arm: Arm`.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Its name.
    pub name: Ident,
    /// Its type's name.
    pub ty: Ident,
    /// The whole parameter.
    pub span: Span,
}

/// `{ … }`: nodes in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// The nodes.
    pub nodes: Vec<Node>,
    /// From `{` to `}`.
    pub span: Span,
}

/// A node and its place.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// What it is.
    pub kind: NodeKind,
    /// The whole node.
    pub span: Span,
}

/// What a node is.
#[derive(Debug, Clone, PartialEq)]
pub enum NodeKind {
    /// `sequence { … }`.
    Sequence(Block),
    /// `fallback { … }`.
    Fallback(Block),
    /// `parallel { … }` or `parallel(success: n) { … }`.
    Parallel {
        /// The success count, when written.
        success: Option<Number>,
        /// The children.
        body: Block,
    },
    /// `retry n { … }` or `retry forever { … }` (`attempts` is `None`).
    Retry {
        /// How many attempts.
        attempts: Option<Number>,
        /// What is tried.
        body: Block,
    },
    /// `timeout 5 s { … }`.
    Timeout {
        /// The amount.
        amount: Number,
        /// Its unit.
        unit: Ident,
        /// What is timed.
        body: Block,
    },
    /// `run Tree`.
    Run(Ident),
    /// `one_arm arm_y { … }`.
    OneArm {
        /// The arm.
        arm: Ident,
        /// Its nodes.
        body: Block,
    },
    /// `uncoordinated { arm_x { … } arm_y { … } }`.
    Uncoordinated {
        /// One sequence per arm.
        branches: Vec<ArmBlock>,
        /// From `{` to `}`.
        braces: Span,
    },
    /// `synchronous { … }`.
    Synchronous(Block),
    /// `sequential { dominant arm_x { … } reference arm_y { … } }`.
    Sequential {
        /// The arms' parts, as written.
        roles: Vec<RoleBlock>,
        /// From `{` to `}`.
        braces: Span,
    },
    /// `handover mug from arm_x to arm_y { … }`.
    Handover {
        /// The object handed over.
        object: Word,
        /// The giving arm.
        from: Ident,
        /// The taking arm.
        to: Ident,
        /// Its nodes.
        body: Block,
    },
    /// `Grasp(object: pan)` or `reach(…)`.
    Call(Call),
}

/// `arm_x { … }` in an `uncoordinated` block.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmBlock {
    /// The arm.
    pub arm: Ident,
    /// Its nodes.
    pub body: Block,
    /// The whole branch.
    pub span: Span,
}

/// The role of an arm in a sequential block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// It brings its object to the reference object.
    Dominant,
    /// It holds the reference object.
    Reference,
}

impl Role {
    /// The keyword.
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Dominant => "dominant",
            Role::Reference => "reference",
        }
    }
}

/// `dominant arm_x { … }` in a `sequential` block.
#[derive(Debug, Clone, PartialEq)]
pub struct RoleBlock {
    /// The role.
    pub role: Role,
    /// The arm.
    pub arm: Ident,
    /// Its nodes.
    pub body: Block,
    /// The whole part.
    pub span: Span,
}

/// A call of a catalog node or of a subtree.
#[derive(Debug, Clone, PartialEq)]
pub struct Call {
    /// The node's ID or the subtree's name.
    pub name: Ident,
    /// The arguments, as written.
    pub args: Vec<Arg>,
    /// From `(` to `)`.
    pub parens: Span,
    /// `as name`.
    pub label: Option<Word>,
}

/// `port: value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Arg {
    /// The port or parameter.
    pub name: Ident,
    /// The value.
    pub value: Value,
    /// The whole argument.
    pub span: Span,
}

/// A value and its place.
#[derive(Debug, Clone, PartialEq)]
pub struct Value {
    /// What it is.
    pub kind: ValueKind,
    /// Where it is.
    pub span: Span,
}

/// What a value is, as written.
// Values live only as long as a syntax tree; boxing the pose would cost more than it saves.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum ValueKind {
    /// A bare word: an arm, an object, a pattern.
    Ident(String),
    /// A quoted string: taken as the literal text.
    Str(String),
    /// `{key}` (`quoted` when written `{"…"}`).
    Key {
        /// The key.
        name: String,
        /// Written in quotes.
        quoted: bool,
    },
    /// `$param`.
    Param(String),
    /// A number and its unit.
    Quantity {
        /// The number.
        number: Number,
        /// The unit, if any.
        unit: Option<Ident>,
    },
    /// A pose.
    Pose(PoseLit),
}

/// A pose literal.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum PoseLit {
    /// `identity`.
    Identity,
    /// A translation, a rotation, or both (at least one).
    Parts {
        /// `(x, y, z) unit`.
        translation: Option<Translation>,
        /// The rotation.
        rotation: Option<Rotation>,
    },
}

/// `(x, y, z) unit`.
#[derive(Debug, Clone, PartialEq)]
pub struct Translation {
    /// x, y, z.
    pub xyz: [Number; 3],
    /// `m`, `cm` or `mm`.
    pub unit: Ident,
}

/// A rotation.
#[derive(Debug, Clone, PartialEq)]
pub enum Rotation {
    /// `rpy(r, p, y) unit`.
    Rpy {
        /// Roll, pitch, yaw.
        angles: [Number; 3],
        /// `deg` or `rad`.
        unit: Ident,
    },
    /// `quat(qx, qy, qz, qw)`.
    Quat([Number; 4]),
    /// `axis(x, y, z) angle unit`.
    Axis {
        /// The axis.
        axis: [Number; 3],
        /// The angle.
        angle: Number,
        /// `deg` or `rad`.
        unit: Ident,
    },
}
