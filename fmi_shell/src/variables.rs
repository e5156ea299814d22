//! The variable table: one static list of [`Variable`]s per FMU from which the value store,
//! the getters/setters, `modelDescription.xml` and the documentation are all derived.
//!
//! The value reference of a variable is its position in the table. Models address their
//! variables through typed handles ([`RealVar`], [`IntegerVar`], [`BooleanVar`],
//! [`StringVar`]) resolved from the name at compile time with [`real_var`] and friends, so a
//! misspelt name or a wrong type is a build error, and no name is looked up at step time.

use serde::{Deserialize, Serialize};

/// FMI 2.0 base type of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    String,
}

impl Kind {
    /// Element name used in modelDescription.xml.
    pub const fn xml_name(self) -> &'static str {
        match self {
            Kind::Real => "Real",
            Kind::Integer => "Integer",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
        }
    }
}

/// FMI 2.0 causality (§2.2.7). `local` and `independent` are not used by these FMUs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

impl Causality {
    pub const fn xml_name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

/// FMI 2.0 variability (§2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    pub const fn xml_name(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI 2.0 `initial` attribute (§2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Initial {
    pub const fn xml_name(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// The value a variable holds right after instantiation. For `initial="exact"` variables
/// this is the FMI start value written to modelDescription.xml; for calculated outputs it is
/// the value a getter returns until the model has computed the output (not written to the
/// XML, which forbids a start value there).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(&'static str),
}

/// One scalar variable of the FMU interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub kind: Kind,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub start: Start,
    pub unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub description: &'static str,
}

impl Variable {
    const fn new(name: &'static str, kind: Kind, causality: Causality, description: &'static str) -> Self {
        let start = match kind {
            Kind::Real => Start::Real(0.0),
            Kind::Integer => Start::Integer(0),
            Kind::Boolean => Start::Boolean(false),
            Kind::String => Start::String(""),
        };
        let (variability, initial) = match causality {
            Causality::Parameter => (Variability::Fixed, Some(Initial::Exact)),
            Causality::CalculatedParameter => (Variability::Fixed, Some(Initial::Calculated)),
            Causality::Input => (
                match kind {
                    Kind::Real => Variability::Continuous,
                    _ => Variability::Discrete,
                },
                None,
            ),
            Causality::Output | Causality::Local => (
                match kind {
                    Kind::Real => Variability::Continuous,
                    _ => Variability::Discrete,
                },
                Some(Initial::Calculated),
            ),
        };
        Variable { name, kind, causality, variability, initial, start, unit: None, min: None, max: None, description }
    }

    /// A Real variable with the default variability/initial of its causality.
    pub const fn real(name: &'static str, causality: Causality, description: &'static str) -> Self {
        Self::new(name, Kind::Real, causality, description)
    }
    pub const fn integer(name: &'static str, causality: Causality, description: &'static str) -> Self {
        Self::new(name, Kind::Integer, causality, description)
    }
    pub const fn boolean(name: &'static str, causality: Causality, description: &'static str) -> Self {
        Self::new(name, Kind::Boolean, causality, description)
    }
    pub const fn string(name: &'static str, causality: Causality, description: &'static str) -> Self {
        Self::new(name, Kind::String, causality, description)
    }

    /// Start (or initial) value of a Real variable.
    pub const fn start(mut self, value: f64) -> Self {
        self.start = Start::Real(value);
        self
    }
    pub const fn start_int(mut self, value: i32) -> Self {
        self.start = Start::Integer(value);
        self
    }
    pub const fn start_bool(mut self, value: bool) -> Self {
        self.start = Start::Boolean(value);
        self
    }
    pub const fn start_str(mut self, value: &'static str) -> Self {
        self.start = Start::String(value);
        self
    }
    /// Physical unit (must be one of [`crate::units::UNITS`]).
    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }
    /// Inclusive range; setters reject values outside it.
    pub const fn range(mut self, min: f64, max: f64) -> Self {
        self.min = Some(min);
        self.max = Some(max);
        self
    }
    pub const fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }
    pub const fn variability(mut self, variability: Variability) -> Self {
        self.variability = variability;
        self
    }

    /// Whether the start value is written to modelDescription.xml (FMI 2.0: required for
    /// inputs and `initial="exact"|"approx"`, forbidden for `calculated`).
    pub const fn has_xml_start(&self) -> bool {
        !matches!(self.initial, Some(Initial::Calculated))
    }

    /// Whether a setter may change this variable in the given phase (FMI 2.0 §2.2.7, the
    /// table of which variables may be set before, during and after initialisation).
    pub fn settable_in(&self, phase: SetPhase) -> bool {
        if self.variability == Variability::Constant {
            return false;
        }
        match phase {
            SetPhase::BeforeInitialization => {
                self.causality == Causality::Input
                    || matches!(self.initial, Some(Initial::Exact) | Some(Initial::Approx))
            }
            SetPhase::InitializationMode => {
                self.causality == Causality::Input || matches!(self.initial, Some(Initial::Exact))
            }
            SetPhase::Simulation => {
                self.causality == Causality::Input
                    || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
            }
        }
    }
}

/// The three phases in which setters are legal at all.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetPhase {
    BeforeInitialization,
    InitializationMode,
    Simulation,
}

/// Handle of a Real variable: its slot in [`Values::real`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RealVar(pub usize);
/// Handle of an Integer variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IntegerVar(pub usize);
/// Handle of a Boolean variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BooleanVar(pub usize);
/// Handle of a String variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StringVar(pub usize);

const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// Slot of the variable `name` among the variables of its kind. Evaluated in `const` items,
/// so a missing name or wrong kind stops the build; never call it at run time.
#[allow(clippy::panic)]
const fn slot_of(table: &[Variable], name: &str, kind: Kind) -> usize {
    let mut slot = 0;
    let mut i = 0;
    while i < table.len() {
        let same_kind = table[i].kind as u8 == kind as u8;
        if str_eq(table[i].name, name) {
            if !same_kind {
                panic!("variable has another type than the handle asks for");
            }
            return slot;
        }
        if same_kind {
            slot += 1;
        }
        i += 1;
    }
    panic!("no variable of that name in the table");
}

/// Declares an FMU's variables once: the table (the value reference of a variable is its
/// position), per variable the typed handle the model reads and writes it through, and the
/// mapping between the variables and the model's input and output structs, as
/// Reference-FMUs' `config.h` does for C.
///
/// ```
/// use fmi_shell::Causality::*;
/// pub struct In { pub ice_on: bool }
/// pub struct Out { pub soc: f64 }
/// fmi_shell::variable_table! {
///     /// The table.
///     pub const VARIABLES = [
///         SOC_INIT = real("soc_init", Parameter, "Initial SOC").start(0.9).unit("1");
///         ICE_ON = boolean("ice_on", Input, "ICE enabled") <= ice_on;
///         SOC = real("soc", Output, "State of charge").unit("1") => out.soc;
///     ];
///     inputs fn read_inputs(io) -> In;
///     outputs fn write_outputs(io, out: &Out);
/// }
/// assert_eq!((VARIABLES.len(), SOC_INIT, ICE_ON), (3, fmi_shell::RealVar(0), fmi_shell::BooleanVar(0)));
/// let mut io = fmi_shell::Values::from_table(VARIABLES);
/// write_outputs(&mut io, &Out { soc: 0.7 });
/// io[ICE_ON] = true;
/// assert_eq!((io[SOC], read_inputs(&io).ice_on), (0.7, true));
/// ```
///
/// Each entry is `HANDLE = kind("name", causality, "description")` with any builder calls of
/// [`Variable`] after it; `kind` is `real`, `integer`, `boolean` or `string`, and `HANDLE` a
/// [`RealVar`], [`IntegerVar`], [`BooleanVar`] or [`StringVar`] (found by name at compile
/// time: a handle of the wrong kind does not compile). An entry may end in `<= field`: the
/// variable is that field of the input struct, which the reader declared after the table as
/// `inputs fn NAME(io) -> Struct;` builds (a field left out, or one the struct does not have,
/// does not compile); or in `=> expression`: the writer `outputs fn NAME(io, arguments);`
/// stores the expression, written in the writer's arguments, into the variable.
#[macro_export]
macro_rules! variable_table {
    (
        $(#[$meta:meta])*
        $vis:vis const $table:ident = [
            $( $handle:ident = $kind:ident ( $name:literal $(, $arg:expr)* $(,)? ) $( . $method:ident ( $($marg:expr),* $(,)? ) )*
               $( <= $field:ident )? $( => $value:expr )? ; )*
        ];
        $( inputs $rvis:vis fn $read:ident ( $rio:ident ) -> $input:ident ; )?
        $( outputs $wvis:vis fn $write:ident ( $wio:ident $(, $warg:ident : $wty:ty)* $(,)? ) ; )?
    ) => {
        $(#[$meta])*
        $vis const $table: &[$crate::Variable] = &[
            $( $crate::Variable::$kind($name $(, $arg)*) $( .$method($($marg),*) )* ),*
        ];
        $( $crate::variable_table!(@handle $vis $table $handle $kind $name); )*
        $crate::variable_table!(@reader [$( $rvis fn $read($rio) -> $input )?] [$( $handle $( <= $field )? ; )*]);
        $crate::variable_table!(@writer [$( $wvis fn $write($wio $(, $warg: $wty)*) )?] [$( $handle $( => $value )? ; )*]);
    };
    (@reader [] [$($entries:tt)*]) => {};
    (@reader [$rvis:vis fn $read:ident ($rio:ident) -> $input:ident] [$( $handle:ident $( <= $field:ident )? ; )*]) => {
        /// The model's inputs from the input variables (the table's `<=` entries).
        $rvis fn $read($rio: &$crate::Values) -> $input {
            $input { $( $( $field: $rio[$handle], )? )* }
        }
    };
    (@writer [] [$($entries:tt)*]) => {};
    (@writer [$wvis:vis fn $write:ident ($wio:ident $(, $warg:ident : $wty:ty)*)] [$( $handle:ident $( => $value:expr )? ; )*]) => {
        /// Stores the model's outputs into the output variables (the table's `=>` entries).
        $wvis fn $write($wio: &mut $crate::Values $(, $warg: $wty)*) {
            $( $( $wio[$handle] = $value; )? )*
        }
    };
    (@handle $vis:vis $table:ident $handle:ident real $name:literal) => {
        $vis const $handle: $crate::RealVar = $crate::real_var($table, $name);
    };
    (@handle $vis:vis $table:ident $handle:ident integer $name:literal) => {
        $vis const $handle: $crate::IntegerVar = $crate::integer_var($table, $name);
    };
    (@handle $vis:vis $table:ident $handle:ident boolean $name:literal) => {
        $vis const $handle: $crate::BooleanVar = $crate::boolean_var($table, $name);
    };
    (@handle $vis:vis $table:ident $handle:ident string $name:literal) => {
        $vis const $handle: $crate::StringVar = $crate::string_var($table, $name);
    };
}

/// Compile-time handle of the Real variable `name`.
pub const fn real_var(table: &[Variable], name: &str) -> RealVar {
    RealVar(slot_of(table, name, Kind::Real))
}
/// Compile-time handle of the Integer variable `name`.
pub const fn integer_var(table: &[Variable], name: &str) -> IntegerVar {
    IntegerVar(slot_of(table, name, Kind::Integer))
}
/// Compile-time handle of the Boolean variable `name`.
pub const fn boolean_var(table: &[Variable], name: &str) -> BooleanVar {
    BooleanVar(slot_of(table, name, Kind::Boolean))
}
/// Compile-time handle of the String variable `name`.
pub const fn string_var(table: &[Variable], name: &str) -> StringVar {
    StringVar(slot_of(table, name, Kind::String))
}

/// Where a value reference points: its kind and slot in the [`Values`] store.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Slot {
    pub kind: Kind,
    pub index: usize,
}

/// The per-kind slot of every variable of a table, in table order (index = value reference).
pub fn slots(table: &[Variable]) -> Vec<Slot> {
    let mut counts = [0usize; 4];
    table
        .iter()
        .map(|v| {
            let k = v.kind as usize;
            let slot = Slot { kind: v.kind, index: counts[k] };
            counts[k] += 1;
            slot
        })
        .collect()
}

/// The current value of every variable, one vector per kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Values {
    pub real: Vec<f64>,
    pub integer: Vec<i32>,
    pub boolean: Vec<bool>,
    pub string: Vec<String>,
}

impl Values {
    /// Store holding every variable's start (initial) value.
    pub fn from_table(table: &[Variable]) -> Self {
        let mut values = Values { real: Vec::new(), integer: Vec::new(), boolean: Vec::new(), string: Vec::new() };
        for v in table {
            match v.start {
                Start::Real(x) => values.real.push(x),
                Start::Integer(x) => values.integer.push(x),
                Start::Boolean(x) => values.boolean.push(x),
                Start::String(x) => values.string.push(x.to_owned()),
            }
        }
        values
    }

    /// Whether `other` holds the same value as `self` for every variable of `table` with
    /// causality `parameter` (bitwise for Reals).
    pub fn same_parameters(&self, other: &Values, table: &[Variable]) -> bool {
        table.iter().zip(slots(table)).all(|(v, s)| {
            v.causality != Causality::Parameter
                || match s.kind {
                    Kind::Real => {
                        self.real.get(s.index).map(|x| x.to_bits()) == other.real.get(s.index).map(|x| x.to_bits())
                    }
                    Kind::Integer => self.integer.get(s.index) == other.integer.get(s.index),
                    Kind::Boolean => self.boolean.get(s.index) == other.boolean.get(s.index),
                    Kind::String => self.string.get(s.index) == other.string.get(s.index),
                }
        })
    }

    /// Whether the store has the shape of `table` (used to reject foreign FMU states).
    pub fn fits(&self, table: &[Variable]) -> bool {
        let mut counts = [0usize; 4];
        for v in table {
            counts[v.kind as usize] += 1;
        }
        counts == [self.real.len(), self.integer.len(), self.boolean.len(), self.string.len()]
    }
}

impl std::ops::Index<RealVar> for Values {
    type Output = f64;
    fn index(&self, var: RealVar) -> &f64 {
        &self.real[var.0]
    }
}
impl std::ops::IndexMut<RealVar> for Values {
    fn index_mut(&mut self, var: RealVar) -> &mut f64 {
        &mut self.real[var.0]
    }
}
impl std::ops::Index<IntegerVar> for Values {
    type Output = i32;
    fn index(&self, var: IntegerVar) -> &i32 {
        &self.integer[var.0]
    }
}
impl std::ops::IndexMut<IntegerVar> for Values {
    fn index_mut(&mut self, var: IntegerVar) -> &mut i32 {
        &mut self.integer[var.0]
    }
}
impl std::ops::Index<BooleanVar> for Values {
    type Output = bool;
    fn index(&self, var: BooleanVar) -> &bool {
        &self.boolean[var.0]
    }
}
impl std::ops::IndexMut<BooleanVar> for Values {
    fn index_mut(&mut self, var: BooleanVar) -> &mut bool {
        &mut self.boolean[var.0]
    }
}
impl std::ops::Index<StringVar> for Values {
    type Output = String;
    fn index(&self, var: StringVar) -> &String {
        &self.string[var.0]
    }
}
impl std::ops::IndexMut<StringVar> for Values {
    fn index_mut(&mut self, var: StringVar) -> &mut String {
        &mut self.string[var.0]
    }
}

/// Checks a table for the rules FMI 2.0 and this shell rely on: unique, legal names; start
/// values of the right kind; legal causality/variability/initial combinations; known units;
/// ranges that contain the start value. Returns every problem found.
pub fn check_table(table: &[Variable]) -> Vec<String> {
    let mut problems = Vec::new();
    for (i, v) in table.iter().enumerate() {
        if v.name.is_empty() || !v.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            problems.push(format!("variable {i}: name '{}' is not a flat identifier", v.name));
        }
        if table[..i].iter().any(|w| w.name == v.name) {
            problems.push(format!("variable '{}' is declared twice", v.name));
        }
        let start_kind = match v.start {
            Start::Real(_) => Kind::Real,
            Start::Integer(_) => Kind::Integer,
            Start::Boolean(_) => Kind::Boolean,
            Start::String(_) => Kind::String,
        };
        if start_kind != v.kind {
            problems.push(format!("variable '{}': start value of another type", v.name));
        }
        if v.variability == Variability::Continuous && v.kind != Kind::Real {
            problems.push(format!("variable '{}': only Real variables can be continuous", v.name));
        }
        let legal = match v.causality {
            Causality::Parameter | Causality::CalculatedParameter => {
                matches!(v.variability, Variability::Fixed | Variability::Tunable)
            }
            Causality::Input => matches!(v.variability, Variability::Discrete | Variability::Continuous),
            Causality::Output => !matches!(v.variability, Variability::Fixed | Variability::Tunable),
            Causality::Local => true,
        };
        if !legal {
            problems.push(format!("variable '{}': illegal causality/variability combination", v.name));
        }
        if v.causality == Causality::Input && v.initial.is_some() {
            problems.push(format!("variable '{}': inputs take no initial attribute in FMI 2.0", v.name));
        }
        if let Some(unit) = v.unit {
            if crate::units::lookup(unit).is_none() {
                problems.push(format!("variable '{}': unit '{unit}' is not defined", v.name));
            }
            if v.kind != Kind::Real {
                problems.push(format!("variable '{}': only Real variables carry a unit", v.name));
            }
        }
        if let (Start::Real(x), true) = (v.start, v.has_xml_start()) {
            if v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m) || !x.is_finite() {
                problems.push(format!("variable '{}': start {x} outside [min, max]", v.name));
            }
        }
        if let Start::Integer(x) = v.start {
            let x = f64::from(x);
            if v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m) {
                problems.push(format!("variable '{}': start {x} outside [min, max]", v.name));
            }
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    const TABLE: &[Variable] = &[
        Variable::real("a", Causality::Parameter, "a").start(1.0).range(0.0, 2.0),
        Variable::integer("n", Causality::Parameter, "n").start_int(3),
        Variable::real("b", Causality::Input, "b").unit("m/s"),
        Variable::boolean("on", Causality::Output, "on"),
        Variable::real("c", Causality::Output, "c").unit("W"),
    ];
    const A: RealVar = real_var(TABLE, "a");
    const B: RealVar = real_var(TABLE, "b");
    const C: RealVar = real_var(TABLE, "c");
    const N: IntegerVar = integer_var(TABLE, "n");
    const ON: BooleanVar = boolean_var(TABLE, "on");

    #[test]
    fn handles_are_slots_per_kind() {
        assert_eq!((A.0, B.0, C.0, N.0, ON.0), (0, 1, 2, 0, 0));
        let values = Values::from_table(TABLE);
        assert_eq!(values[A], 1.0);
        assert_eq!(values[N], 3);
        assert!(!values[ON]);
        assert!(values.fits(TABLE));
        let s = slots(TABLE);
        assert_eq!(s[4], Slot { kind: Kind::Real, index: 2 });
    }

    #[test]
    fn settable_follows_fmi_table() {
        let [a, _, b, on, _] = [TABLE[0], TABLE[1], TABLE[2], TABLE[3], TABLE[4]];
        assert!(a.settable_in(SetPhase::BeforeInitialization));
        assert!(a.settable_in(SetPhase::InitializationMode));
        assert!(!a.settable_in(SetPhase::Simulation), "fixed parameter after initialisation");
        assert!(b.settable_in(SetPhase::Simulation));
        assert!(!on.settable_in(SetPhase::BeforeInitialization), "calculated output");
        assert!(!on.settable_in(SetPhase::Simulation));
    }

    #[test]
    fn table_check_finds_problems() {
        assert!(check_table(TABLE).is_empty(), "{:?}", check_table(TABLE));
        let bad = [
            Variable::real("x y", Causality::Parameter, "").start(5.0).range(0.0, 1.0),
            Variable::real("x y", Causality::Input, "").unit("furlong"),
            Variable::integer("k", Causality::Output, "").variability(Variability::Continuous),
        ];
        let problems = check_table(&bad);
        assert_eq!(problems.len(), 6, "{problems:?}");
    }

    #[test]
    fn parameter_comparison_ignores_inputs() {
        let a = Values::from_table(TABLE);
        let mut b = a.clone();
        b[B] = 5.0;
        assert!(a.same_parameters(&b, TABLE));
        b[A] = 1.5;
        assert!(!a.same_parameters(&b, TABLE));
    }
}
