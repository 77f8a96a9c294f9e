//! Named parameters, each declared once: the field, its default, its unit and its doc.
//!
//! Every tunable number of Duet (conditioning, interaction analysis, coordination, motion
//! patterns, grasp retargeting, the runtime) is a field of a parameter struct declared with
//! [`declare_parameters!`]. The macro writes the struct, its `Default`, and a table of
//! [`Parameter`]s from that one declaration, so that the manifest's keys, the report's
//! parameter table and the book's tables cannot miss a field or disagree on a default.
//!
//! It lives in the stdlib, the one crate that both the passes and the runtime depend on.

/// One named parameter as the manifest spells it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameter {
    /// The name, as a key of the manifest's table (`window_s`).
    pub name: &'static str,
    /// The physical unit (`s`, `m`, `bits`, `deg`, `Hz`, `1` for a plain number).
    pub unit: &'static str,
    /// The default; `None` where the default is "not set" (the native clock rate).
    pub default: Option<f64>,
    /// The field's documentation as written: its `///` lines, each ending in a newline.
    pub doc: &'static str,
}

impl Parameter {
    /// The documentation as one paragraph.
    pub fn description(&self) -> String {
        self.doc.split_whitespace().collect::<Vec<_>>().join(" ")
    }
}

/// A value a parameter field can hold: a number, or a number that may be unset.
pub trait ParameterValue {
    /// The value as a number; `None` when unset.
    fn number(&self) -> Option<f64>;
    /// Sets it to `value`.
    fn set_number(&mut self, value: f64);
}

impl ParameterValue for f64 {
    fn number(&self) -> Option<f64> {
        Some(*self)
    }

    fn set_number(&mut self, value: f64) {
        *self = value;
    }
}

impl ParameterValue for Option<f64> {
    fn number(&self) -> Option<f64> {
        *self
    }

    fn set_number(&mut self, value: f64) {
        *self = Some(value);
    }
}

/// Declares a parameter struct once. Each field gives its doc, type and default; a field with
/// `unit "…"` is a named parameter (an `f64` or `Option<f64>`), listed by `PARAMETERS()` and
/// settable by name; a field without one is plain configuration.
///
/// ```
/// duet_stdlib::declare_parameters! {
///     /// How a pass is tuned.
///     #[derive(Debug, Clone, Copy, PartialEq)]
///     pub struct Tuning {
///         /// Length of the window (s).
///         pub window_s: f64 = 0.5, unit "s";
///         /// Log every step.
///         pub verbose: bool = false;
///     }
/// }
/// let mut tuning = Tuning::default();
/// assert!(tuning.set("window_s", 1.0));
/// assert_eq!(tuning.get("window_s"), Some(1.0));
/// assert!(!tuning.set("verbose", 1.0));
/// assert_eq!(Tuning::parameters()[0].unit, "s");
/// ```
#[macro_export]
macro_rules! declare_parameters {
    (
        $(#[$struct_meta:meta])*
        $struct_vis:vis struct $name:ident {
            $(
                $(#[doc = $doc:literal])*
                $field_vis:vis $field:ident : $ty:ty = $default:expr $(, unit $unit:literal)?;
            )*
        }
    ) => {
        $(#[$struct_meta])*
        $struct_vis struct $name {
            $(
                $(#[doc = $doc])*
                $field_vis $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                $name {
                    $($field: $default,)*
                }
            }
        }

        impl $name {
            /// The named parameters (the fields with a unit), in declaration order, with their
            /// defaults.
            // Pushed one field at a time: only the fields with a unit are parameters.
            #[allow(clippy::vec_init_then_push)]
            pub fn parameters() -> Vec<$crate::parameters::Parameter> {
                let defaults = <$name as Default>::default();
                let mut parameters = Vec::new();
                $(
                    $crate::declare_parameters!(
                        @push parameters (defaults.$field) $field [$($doc),*] $($unit)?
                    );
                )*
                parameters
            }

            /// Sets the named parameter `name`; `false` when there is no such parameter.
            pub fn set(&mut self, name: &str, value: f64) -> bool {
                $(
                    $crate::declare_parameters!(
                        @set name value (self.$field) $field $($unit)?
                    );
                )*
                false
            }

            /// The value of the named parameter `name`; `None` when there is no such
            /// parameter or it is unset.
            pub fn get(&self, name: &str) -> Option<f64> {
                $(
                    $crate::declare_parameters!(@get name (self.$field) $field $($unit)?);
                )*
                None
            }
        }
    };
    (@push $list:ident ($($value:tt)*) $field:ident [$($doc:literal),*] $unit:literal) => {
        $list.push($crate::parameters::Parameter {
            name: stringify!($field),
            unit: $unit,
            default: $crate::parameters::ParameterValue::number(&$($value)*),
            doc: concat!($($doc, "\n"),*),
        })
    };
    (@push $list:ident ($($value:tt)*) $field:ident [$($doc:literal),*]) => {};
    (@set $name:ident $value:ident ($($target:tt)*) $field:ident $unit:literal) => {
        if $name == stringify!($field) {
            $crate::parameters::ParameterValue::set_number(&mut $($target)*, $value);
            return true;
        }
    };
    (@set $name:ident $value:ident ($($target:tt)*) $field:ident) => {};
    (@get $name:ident ($($target:tt)*) $field:ident $unit:literal) => {
        if $name == stringify!($field) {
            return $crate::parameters::ParameterValue::number(&$($target)*);
        }
    };
    (@get $name:ident ($($target:tt)*) $field:ident) => {};
}
