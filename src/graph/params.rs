//! Checked parameter values: every declared parameter of a node, in declaration order,
//! with defaults filled in and ranges enforced, so passes never see an invalid value.

use super::document::ParamValue;
use super::spec::{ParamSpec, ParamType};

/// A parameter value that passed its kind's type and range check.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A float inside its range.
    Float(f32),
    /// An integer inside its range.
    Int(i32),
    /// A flag.
    Bool(bool),
    /// One of the declared option names.
    Choice(&'static str),
    /// Three floats inside their range.
    Vec3([f32; 3]),
    /// A path string, empty for "built-in".
    Path(String),
}

/// All parameters of one node instance, in the kind's declaration order.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSet {
    values: Vec<(&'static str, Value)>,
}

impl ParamSet {
    /// Every parameter at its default.
    pub fn defaults(specs: &[ParamSpec]) -> Self {
        let values = specs
            .iter()
            .map(|p| (p.name, default_value(&p.ty)))
            .collect();
        ParamSet { values }
    }

    /// Replaces one value; `value` must already be checked against the same spec.
    pub fn set(&mut self, name: &str, value: Value) {
        if let Some(slot) = self.values.iter_mut().find(|(n, _)| *n == name) {
            slot.1 = value;
        }
    }

    /// A copy with the float parameters `names` multiplied by `factor`: a kind's
    /// lengths in pixels at `factor`× the size (`NodeKind::supersampled`).
    pub fn with_floats_scaled(&self, names: &[&str], factor: u32) -> ParamSet {
        let mut scaled = self.clone();
        for name in names {
            scaled.set(name, Value::Float(self.f32(name) * factor as f32));
        }
        scaled
    }

    /// A copy with `carried`'s values after its own, those whose names it lacks: a
    /// node's parameters with those a parameter input carries to it
    /// ([`super::Graph::with_params_carried`]).
    pub fn with_carried(&self, carried: &ParamSet) -> ParamSet {
        let mut values = self.values.clone();
        for (name, value) in &carried.values {
            if !values.iter().any(|(n, _)| n == name) {
                values.push((name, value.clone()));
            }
        }
        ParamSet { values }
    }

    /// The value of `name`. Panics only if a node implementation asks for a parameter its
    /// own spec does not declare (a programming error, caught by the node's tests).
    pub fn get(&self, name: &str) -> &Value {
        &self
            .values
            .iter()
            .find(|(n, _)| *n == name)
            .unwrap_or_else(|| panic!("parameter `{name}` is not declared by this node kind"))
            .1
    }

    /// A float parameter (an int parameter is widened).
    pub fn f32(&self, name: &str) -> f32 {
        match self.get(name) {
            Value::Float(x) => *x,
            Value::Int(i) => *i as f32,
            Value::Bool(b) => f32::from(u8::from(*b)),
            other => panic!("parameter `{name}` is {other:?}, not a number"),
        }
    }

    /// An integer parameter.
    pub fn i32(&self, name: &str) -> i32 {
        match self.get(name) {
            Value::Int(i) => *i,
            other => panic!("parameter `{name}` is {other:?}, not an integer"),
        }
    }

    /// A flag parameter.
    pub fn bool(&self, name: &str) -> bool {
        match self.get(name) {
            Value::Bool(b) => *b,
            other => panic!("parameter `{name}` is {other:?}, not a flag"),
        }
    }

    /// A choice parameter's option name.
    pub fn choice(&self, name: &str) -> &'static str {
        match self.get(name) {
            Value::Choice(c) => c,
            other => panic!("parameter `{name}` is {other:?}, not a choice"),
        }
    }

    /// A vector parameter.
    pub fn vec3(&self, name: &str) -> [f32; 3] {
        match self.get(name) {
            Value::Vec3(v) => *v,
            other => panic!("parameter `{name}` is {other:?}, not a vector"),
        }
    }

    /// A path parameter ("" = none).
    pub fn path(&self, name: &str) -> &str {
        match self.get(name) {
            Value::Path(p) => p,
            other => panic!("parameter `{name}` is {other:?}, not a path"),
        }
    }

    /// Name/value pairs in declaration order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, &Value)> {
        self.values.iter().map(|(n, v)| (*n, v))
    }
}

/// The declared default of a parameter type.
pub fn default_value(ty: &ParamType) -> Value {
    match ty {
        ParamType::Float { default, .. } => Value::Float(*default),
        ParamType::Int { default, .. } => Value::Int(*default),
        ParamType::Bool { default } => Value::Bool(*default),
        ParamType::Choice { default, .. } => Value::Choice(default),
        ParamType::Vec3 { default, .. } => Value::Vec3(*default),
        ParamType::Path => Value::Path(String::new()),
    }
}

/// Checks a written value against its declaration. The error says what was expected.
pub fn check_value(spec: &ParamSpec, value: &ParamValue) -> Result<Value, String> {
    let expected = || format!("expected {}, found {value}", spec.ty.describe());
    match (&spec.ty, value) {
        (
            ParamType::Float {
                min,
                max,
                min_exclusive,
                ..
            },
            ParamValue::Float(_) | ParamValue::Int(_),
        ) => {
            let written = match value {
                ParamValue::Float(x) => *x,
                ParamValue::Int(i) => *i as f64,
                _ => unreachable!("matched above"),
            };
            // The range is checked on the value the passes will see: 1e-50 becomes 0.0
            // in f32, which `(0, x]` must refuse just like a written 0.
            let x = f64::from(written as f32);
            let below = if *min_exclusive {
                x <= f64::from(*min)
            } else {
                x < f64::from(*min)
            };
            if !x.is_finite() || below || x > f64::from(*max) {
                return Err(format!(
                    "{value} is out of range: expected {}",
                    spec.ty.describe()
                ));
            }
            Ok(Value::Float(x as f32))
        }
        (ParamType::Int { min, max, .. }, ParamValue::Int(i)) => {
            if *i < i64::from(*min) || *i > i64::from(*max) {
                return Err(format!(
                    "{value} is out of range: expected {}",
                    spec.ty.describe()
                ));
            }
            Ok(Value::Int(*i as i32))
        }
        (ParamType::Bool { .. }, ParamValue::Bool(b)) => Ok(Value::Bool(*b)),
        (ParamType::Choice { options, .. }, ParamValue::Text(s)) => options
            .iter()
            .find(|o| **o == s.as_str())
            .map(|o| Value::Choice(o))
            .ok_or_else(|| {
                let hint = super::nearest(s, options.iter().copied())
                    .map(|n| format!(" (did you mean \"{n}\"?)"))
                    .unwrap_or_default();
                format!("\"{s}\" is not an option: {}{hint}", spec.ty.describe())
            }),
        (ParamType::Vec3 { min, max, .. }, ParamValue::List(v)) => {
            if v.len() != 3 {
                return Err(expected());
            }
            let narrowed = v.iter().map(|x| f64::from(*x as f32));
            if narrowed
                .clone()
                .any(|x| !x.is_finite() || x < f64::from(*min) || x > f64::from(*max))
            {
                return Err(format!(
                    "{value} is out of range: expected {}",
                    spec.ty.describe()
                ));
            }
            Ok(Value::Vec3([v[0] as f32, v[1] as f32, v[2] as f32]))
        }
        (ParamType::Path, ParamValue::Text(s)) => Ok(Value::Path(s.clone())),
        _ => Err(expected()),
    }
}

/// The written form of a checked value (for saving a graph edited in memory).
pub fn to_document_value(value: &Value) -> ParamValue {
    match value {
        Value::Float(x) => ParamValue::Float(f32_to_f64_shortest(*x)),
        Value::Int(i) => ParamValue::Int(i64::from(*i)),
        Value::Bool(b) => ParamValue::Bool(*b),
        Value::Choice(c) => ParamValue::Text((*c).to_string()),
        Value::Vec3(v) => ParamValue::List(v.iter().map(|x| f32_to_f64_shortest(*x)).collect()),
        Value::Path(p) => ParamValue::Text(p.clone()),
    }
}

/// The f64 with the same shortest decimal form as `x`: `0.85f32` is written `0.85`, not
/// `0.8500000238418579`, so a saved file says what the user typed (and a file read and
/// saved again keeps its bytes).
fn f32_to_f64_shortest(x: f32) -> f64 {
    format!("{x}").parse().unwrap_or(f64::from(x))
}
