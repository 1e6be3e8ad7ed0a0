//! The registry of diagnostic codes.
//!
//! Every code is listed here exactly once, with a one-line summary and its
//! documentation page (`docs/errors/CODE.md`, embedded into the binary for
//! `bgc explain`). Codes are stable: a retired code keeps its entry and page
//! and is never reused. `tests/registry.rs` checks that every code has a page,
//! a ui test that shows it, and a use in `src/`.

/// A stable diagnostic code such as `E0001` (errors) or `W0001` (warnings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Code(pub &'static str);

impl Code {
    /// The code as text.
    pub fn as_str(self) -> &'static str {
        self.0
    }
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

macro_rules! registry {
    ($($name:ident = $code:literal : $summary:literal;)*) => {
        $(
            #[doc = $summary]
            pub const $name: Code = Code($code);
        )*
        /// Every code with its summary and documentation page, in code order.
        pub const ALL: &[CodeInfo] = &[
            $(CodeInfo {
                code: $name,
                summary: $summary,
                page: include_str!(concat!("../../docs/errors/", $code, ".md")),
            },)*
        ];
    };
}

/// A registry entry.
#[derive(Debug, Clone, Copy)]
pub struct CodeInfo {
    /// The code.
    pub code: Code,
    /// What it means, in a line (the index of `docs/errors/README.md`).
    pub summary: &'static str,
    /// The Markdown page from `docs/errors/`.
    pub page: &'static str,
}

/// Looks up a code by its text (case-insensitive), e.g. for `bgc explain e0001`.
pub fn lookup(text: &str) -> Option<&'static CodeInfo> {
    ALL.iter()
        .find(|info| info.code.0.eq_ignore_ascii_case(text.trim()))
}

registry! {
    SYNTAX = "E0001": "syntax error";
    BAD_NUMBER = "E0002": "a number literal is out of range";
    UNDEFINED_NAME = "E0003": "a name is used but never defined";
    DUPLICATE_NAME = "E0004": "a name is defined twice";
    UNKNOWN_FUNCTION = "E0005": "a call to a function that does not exist";
    ARITY = "E0006": "a function is called with the wrong number of arguments";
    MISSING_NODE = "E0007": "a bond connects to a junction or element that does not exist";
    UNKNOWN_PORT = "E0008": "a bond names a port that the element does not have";
    BOND_COUNT = "E0009": "an element or junction has the wrong number of bonds";
    PORT_REUSED = "E0010": "two bonds use the same port";
    DEFINITION_CYCLE = "E0011": "a parameter, signal or function is defined in terms of itself";
    INVISIBLE_VARIABLE = "E0012": "an expression uses a variable it cannot see";
    DIVISION_BY_ZERO = "E0013": "a constant expression divides by zero";
    NON_FINITE_PARAMETER = "E0014": "a parameter evaluates to infinity or NaN";
    BAD_LAW_TARGET = "E0015": "a law defines a variable this element cannot define";
    LAW_COUNT = "E0016": "a port has no constitutive law, or more than one";
    TWO_PORT_DIRECTION = "E0017": "a transformer or gyrator needs one bond in and one bond out";
    MODULATED_CONSTANT = "E0018": "an unmodulated element uses a signal of the graph";
    BAD_INIT = "E0019": "an initial value is given for something that is not a state";
    BAD_SETTING = "E0020": "an unknown or invalid simulation setting";
    UNSUPPORTED = "E0021": "a reserved construct that this version does not support";
    BAD_BOND = "E0022": "a bond is declared twice or connects a node to itself";
    TOO_DEEP = "E0023": "an expression is nested too deeply";
    INLINE_LIMIT = "E0024": "inlining functions makes an expression too large";
    BAD_CHARACTER = "E0025": "a character that is not allowed where it stands";
    BAD_ARGUMENT = "E0026": "an argument of a built-in function is out of its range";
    JUNCTION_CONFLICT = "E0030": "a causal conflict at a junction";
    SOURCE_CONFLICT = "E0031": "a source or a fixed-causality port is forced against its causality";
    TWO_PORT_CONFLICT = "E0032": "a transformer or gyrator has inconsistent causal strokes";
    STROKE_MISMATCH = "E0033": "a causal stroke written in the model disagrees with the assigned causality";
    NONLINEAR_DERIVATIVE = "E0034": "a storage element whose law cannot be inverted is forced into derivative causality";
    SINGULAR_STRUCTURE = "E0035": "the junction structure leaves a flow or an effort undetermined";
    LOOP_NOT_CONVERGED = "E0040": "an algebraic loop could not be solved";
    SOLVER_FAILED = "E0041": "the solver could not continue";
    NON_FINITE_VALUE = "E0042": "a law produced infinity or NaN during simulation";
    UNKNOWN_PARAMETER = "E0043": "a parameter given on the command line does not exist";
    BAD_STATE_SCALE = "E0044": "a state's nominal value or absolute tolerance is not a positive number";
    SINGULAR_LAW = "E0045": "a law's value or slope grows without bound where the solver stopped";
    EXACT_TOO_LARGE = "E0050": "a model has too many states for the exact solver";
    LOOP_TOO_LARGE = "E0051": "a loop couples too many unknowns to solve together";
    UNKNOWN_SUBMODEL = "E0060": "an instance of a submodel that does not exist";
    BAD_INSTANCE_ARGUMENT = "E0061": "an instance gives a parameter or input its submodel does not have, or gives one twice";
    MISSING_ARGUMENT = "E0062": "a parameter or input without a default is given no value";
    PORT_CONNECTION = "E0063": "a port of an instance is left unconnected or connected twice";
    INNER_PORT = "E0064": "a port of a submodel is not connected inside it, or connected twice";
    PORT_DIRECTION = "E0065": "the power direction reverses through a port";
    BAD_INSTANCE_PORT = "E0066": "a bond names a port an instance does not have, or an instance without a port";
    RECURSIVE_SUBMODEL = "E0067": "a submodel contains itself, or submodels are nested too deeply";
    IMPORT_FAILED = "E0068": "an import cannot be loaded";
    IMPORT_CYCLE = "E0069": "files import each other in a cycle";
    SUBMODEL_CLASH = "E0070": "two submodels of the same name are visible in one file";
    MISPLACED = "E0071": "a statement stands where it is not allowed";
    BAD_INDEX = "E0072": "an index of an array of instances or bonds is wrong";
    TOO_LARGE = "E0073": "the model is too large once its instances are expanded";
    STROKE_DISAGREEMENT = "E0074": "the causal strokes written on bonds joined through a port disagree";
    SUBMODEL_NAME = "E0075": "a submodel's name does not start with a capital letter";
    PORT_DIMENSION = "E0076": "a port joins bonds of different dimensions outside and inside its submodel";
    UNKNOWN_UNIT = "E0080": "a unit that bgc does not know";
    MALFORMED_UNIT = "E0081": "a unit written in a form bgc cannot read";
    LAW_DIMENSION = "E0082": "the two sides of a constitutive law have different dimensions";
    MIXED_DIMENSIONS = "E0083": "values of different dimensions are added, compared or chosen between";
    DIMENSIONLESS_ARGUMENT = "E0084": "a function or an exponent is given a value with a dimension";
    DECLARED_UNIT = "E0085": "a value's dimension disagrees with its unit or with its place";
    ELEMENT_DIMENSION = "E0086": "an element's parameter or modulus does not have the dimension its bonds require";
    BOND_UNITS = "E0087": "bonds that meet at a junction are declared with different units";
    POWER_EXPONENT = "E0088": "a quantity with a dimension is raised to a power bgc cannot follow";
    NOT_LTI = "E0090": "the exact solver needs a linear time-invariant model with piecewise-constant inputs";
    EXACT_OVERFLOW = "E0091": "the exact solution of a linear model overflows";
    TABLE_UNSORTED = "E0095": "the breakpoints of a table do not increase strictly";
    TABLE_VALUE = "E0096": "a value in a table's file is not a finite number";
    TABLE_FILE = "E0097": "a table's file cannot be read";
    TABLE_COLUMN = "E0098": "a table's file has no such column";
    TABLE_TOO_SHORT = "E0099": "a table has fewer than two points";
    DERIVATIVE_CAUSALITY = "W0001": "a storage element is in derivative causality";
    ALGEBRAIC_LOOP = "W0002": "an algebraic loop remains after causality assignment";
    DANGLING_JUNCTION = "W0003": "a junction has fewer than two bonds";
    REVERSED_POWER = "W0004": "the half-arrow of a storage or resistor bond points away from the element";
    UNUSED = "W0005": "a parameter, signal, function or table is never used";
    INVERTED_LAW = "W0010": "a law is used in the causal form it is not written in";
    STROKES_NOT_PREFERRED = "W0011": "the causal strokes written are valid but not the ones the procedure prefers";
    SEARCH_LIMIT = "W0012": "the causality search stopped at its work limit";
    LOOSE_TOLERANCE = "W0015": "a state's absolute tolerance is not far below its scale";
    UNCONTROLLED_STATE = "W0016": "a state's absolute tolerance was too coarse for the magnitude it reached";
    STIFF_EXPLICIT = "W0017": "an explicit method chosen for the run found the model stiff";
    CANCELLING_OUTPUT = "W0018": "an output is a small difference of large states, and their tolerances allow an error of a sizeable part of its range";
    DERIVED_OVERRIDE = "W0020": "a parameter given on the command line is derived from others";
    IGNORED_TOP_LEVEL = "W0030": "the top-level statements of an imported file are not imported";
    INFERRED_UNIT = "W0040": "a number written without a unit takes its dimension from its use";
    ADOPTED_NUMBER = "W0041": "a number beside a quantity is read in SI units where the model writes that quantity in a scaled unit";
}
