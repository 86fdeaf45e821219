//! What to generate: functions with named, fixed-size inputs and outputs.

use pgk_symbolic::{Graph, Id, Symbol};

/// One input of a generated function.
#[derive(Clone, Debug)]
pub enum Input {
    /// `name: &[f64; N]`, element `i` being `symbols[i]`.
    Array {
        /// Parameter name (a Rust identifier).
        name: String,
        /// The symbol carried by each element.
        symbols: Vec<Symbol>,
    },
    /// `name: &Ty`, each symbol read from one number inside the struct.
    Struct {
        /// Parameter name (a Rust identifier).
        name: String,
        /// The type's name (a Rust identifier in scope where the code is included, for
        /// example `Params`).
        ty: String,
        /// Where each symbol is read from.
        fields: Vec<(FieldPath, Symbol)>,
    },
}

/// One number inside a struct input: a field and the array indices after it
/// (`name.base[0][1]` is field `base`, indices `[0, 1]`).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct FieldPath {
    /// The field's name (a Rust identifier).
    pub field: String,
    /// Array indices, outermost first.
    pub indices: Vec<usize>,
}

impl FieldPath {
    /// The path `field[indices[0]][indices[1]]…`.
    pub fn new(field: &str, indices: impl IntoIterator<Item = usize>) -> FieldPath {
        FieldPath {
            field: field.to_owned(),
            indices: indices.into_iter().collect(),
        }
    }
}

impl core::fmt::Display for FieldPath {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.field)?;
        for i in &self.indices {
            write!(f, "[{i}]")?;
        }
        Ok(())
    }
}

impl Input {
    /// An array input.
    pub fn array(name: &str, symbols: &[Symbol]) -> Input {
        Input::Array {
            name: name.to_owned(),
            symbols: symbols.to_vec(),
        }
    }

    /// A struct input.
    pub fn fields(name: &str, ty: &str, fields: Vec<(FieldPath, Symbol)>) -> Input {
        Input::Struct {
            name: name.to_owned(),
            ty: ty.to_owned(),
            fields,
        }
    }

    /// The parameter name.
    pub fn name(&self) -> &str {
        match self {
            Input::Array { name, .. } | Input::Struct { name, .. } => name,
        }
    }
}

/// One output of a generated function: `name: &mut [f64; N]`, element `i` being
/// `values[i]` (matrices are flattened row by row).
#[derive(Clone, Debug)]
pub struct Output {
    /// Parameter name (a Rust identifier).
    pub name: String,
    /// The expressions, in the order they are written.
    pub values: Vec<Id>,
    /// Documentation line for the output (shape, units, frame).
    pub doc: String,
}

impl Output {
    /// An output.
    pub fn new(name: &str, values: Vec<Id>, doc: &str) -> Output {
        Output {
            name: name.to_owned(),
            values,
            doc: doc.to_owned(),
        }
    }
}

/// A function to generate.
#[derive(Clone, Debug)]
pub struct Function {
    /// Function name (a Rust identifier).
    pub name: String,
    /// Documentation, one paragraph per line.
    pub doc: String,
    /// Inputs, in parameter order.
    pub inputs: Vec<Input>,
    /// Intermediate values bound to symbols, in order: `let s = e;` where `e` depends on
    /// the inputs and on earlier bindings only. This is how a model keeps a quantity such
    /// as a leg length `q_i` (defined by a closure equation) or a rotation matrix entry as
    /// one named value whose derivatives are known to the engine (docs/model.md section 2).
    /// Bindings that no output needs are left out.
    pub lets: Vec<(Symbol, Id)>,
    /// Outputs, in parameter order after the inputs.
    pub outputs: Vec<Output>,
}

impl Function {
    /// A function with no inputs and outputs yet.
    pub fn new(name: &str, doc: &str) -> Function {
        Function {
            name: name.to_owned(),
            doc: doc.to_owned(),
            inputs: vec![],
            lets: vec![],
            outputs: vec![],
        }
    }

    /// Adds an input.
    pub fn input(mut self, input: Input) -> Function {
        self.inputs.push(input);
        self
    }

    /// Adds bindings (see [`Function::lets`]).
    pub fn lets(mut self, lets: &[(Symbol, Id)]) -> Function {
        self.lets.extend_from_slice(lets);
        self
    }

    /// Adds an output.
    pub fn output(mut self, name: &str, values: Vec<Id>, doc: &str) -> Function {
        self.outputs.push(Output::new(name, values, doc));
        self
    }
}

/// Which math functions the generated code calls.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Math {
    /// `f64` methods from `std`.
    Std,
    /// The `libm` crate (for `no_std`).
    Libm,
    /// `std` when the including crate's feature `std` is on, `libm` otherwise; except
    /// `f64` `sin_cos`, which is `libm::sincos` in both, so that every build computes the
    /// same bits and a batched lane type can repeat that algorithm lane by lane
    /// (pgk-generated's `Lane::sin_cos`).
    #[default]
    StdFeature,
}

/// The floating-point type of the generated functions' inputs, outputs and arithmetic.
/// Both come from the same lowered program; only the printing differs (types, literals,
/// math calls).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Scalar {
    /// IEEE double precision, `f64`: the constants as the program holds them.
    #[default]
    F64,
    /// IEEE single precision, `f32`, for single-precision FPUs (Cortex-M4F/M7-class
    /// controllers). Every constant is printed as the `f32` nearest to the program's `f64`
    /// constant (correct rounding of that value, then the shortest literal that reads back
    /// as it); math calls are the `f32` methods or libm's `sqrtf`, `sinf`, `cosf`,
    /// `sincosf`, `powf`.
    F32,
}

impl Scalar {
    /// Both scalars, `f64` first.
    pub const ALL: [Scalar; 2] = [Scalar::F64, Scalar::F32];

    /// The Rust type's name, `"f64"` or `"f32"`.
    pub const fn name(self) -> &'static str {
        match self {
            Scalar::F64 => "f64",
            Scalar::F32 => "f32",
        }
    }
}

impl core::fmt::Display for Scalar {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// Options of the emitter.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// The math functions to call.
    pub math: Math,
    /// The scalar type of the generated functions.
    pub scalar: Scalar,
    /// Extra lines for the file header (for example what model and parameters it holds).
    pub header: Vec<String>,
}

/// The batched printing of a model ([`crate::generate_with_lanes`],
/// [`crate::Config::compile_with_lanes`]): the same lowered program as the scalar files,
/// printed over a lane type that holds one state per SIMD lane.
///
/// Every array input and output element, and every value computed from one, is of the
/// type `Lane`, which the module that includes the file defines (structure of arrays:
/// element `k` of each lane value belongs to state `k`). Struct inputs (the robot
/// parameters) and what is computed from them alone stay `f64`, computed once per call
/// for every lane. `Lane` must be `Copy`, have element-wise `+ - * /` with itself and
/// with `f64` on either side, unary `-`, `From<f64>` (a value in every lane), and the
/// methods `sqrt`, `sin`, `cos`, `sin_cos` and `powf(f64)` that the program calls, each
/// lane by lane. Printed in `f64` only. Every function is `#[inline(always)]`, so that a
/// wrapper compiled with `#[target_feature]` gets a copy for its instruction set.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LaneOptions {
    /// The functions to print, by name (each must be one of the model's); printed in the
    /// model's order.
    pub functions: Vec<String>,
    /// Extra lines for the file header.
    pub header: Vec<String>,
}

/// What the generator takes: an expression graph and the functions to emit from it.
/// A model crate (pgk-models) builds one; a build script hands it to [`crate::Config`].
#[derive(Clone, Debug)]
pub struct Model {
    /// The expression graph.
    pub graph: Graph,
    /// The functions to generate.
    pub functions: Vec<Function>,
}
