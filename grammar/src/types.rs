//! The types of values: the catalog's port types and blackboard keys, as the DSL names them,
//! and which literal text fits which type (the rule `duet_backends::validate` applies).

use duet_stdlib::catalog::PortType;

/// The type of a subtree parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ParamType {
    /// A literal of a catalog port type.
    Port(PortType),
    /// A blackboard key, passed as `{key}`.
    Key,
}

impl ParamType {
    /// The type of the name `Arm`, `Object`, `Pose`, `Metres`, `Newtons`, `Pattern` or `Key`.
    pub fn from_name(name: &str) -> Option<ParamType> {
        Some(match name {
            "Key" => ParamType::Key,
            "Arm" => ParamType::Port(PortType::Arm),
            "Object" => ParamType::Port(PortType::Object),
            "Pose" => ParamType::Port(PortType::Pose),
            "Metres" => ParamType::Port(PortType::Metres),
            "Newtons" => ParamType::Port(PortType::Newtons),
            "Pattern" => ParamType::Port(PortType::Pattern),
            _ => return None,
        })
    }

    /// The type's name in the DSL.
    pub fn name(self) -> &'static str {
        match self {
            ParamType::Key => "Key",
            ParamType::Port(kind) => port_type_name(kind),
        }
    }

    /// Every type name, for help lines.
    pub const NAMES: [&'static str; 7] = [
        "Arm", "Object", "Pose", "Metres", "Newtons", "Pattern", "Key",
    ];
}

/// A port type's name in the DSL.
pub fn port_type_name(kind: PortType) -> &'static str {
    match kind {
        PortType::Arm => "Arm",
        PortType::Object => "Object",
        PortType::Pose => "Pose",
        PortType::Metres => "Metres",
        PortType::Newtons => "Newtons",
        PortType::Pattern => "Pattern",
    }
}

/// "an arm", "a pose", … for messages.
pub fn a_value_of(kind: PortType) -> &'static str {
    match kind {
        PortType::Arm => "an arm",
        PortType::Object => "an object",
        PortType::Pose => "a pose",
        PortType::Metres => "a length",
        PortType::Newtons => "a force",
        PortType::Pattern => "a motion pattern",
    }
}

/// How to write a value of the type, for help lines.
pub fn how_to_write(kind: PortType) -> &'static str {
    match kind {
        PortType::Arm => "the arms are arm_x and arm_y",
        PortType::Object => "an object is a name like pan, or a string like \"cover+pan\"",
        PortType::Pose => {
            "write a pose like (10, 0, 50) mm rpy(0, 0, 90) deg, (0, 0, 5) cm, quat(0, 0, 0, 1) or identity"
        }
        PortType::Metres => "write a length with its unit: 10 mm, 1 cm or 0.01 m",
        PortType::Newtons => "write a force with its unit: 20 N",
        PortType::Pattern => "a pattern is a word like wipe, pour or stir",
    }
}

/// Whether `text` is a valid literal of the type: the backends' validator's rule.
pub use duet_backends::validate::literal_fits;
