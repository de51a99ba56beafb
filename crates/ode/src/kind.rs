//! Run-time choice of a method without dynamic dispatch in the step loop.
//!
//! [`MethodKind`] names a method; [`MethodKind::visit`] constructs it and hands it, by value
//! and with its concrete type, to a [`MethodVisitor`], so that the whole integration is
//! monomorphised for the chosen method.

use crate::method::{Auto, Dop853, Method, Rodas4, Verner65};

/// The integration methods a user can choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MethodKind {
    /// Verner's eight-stage 6(5) pair with continuous extension.
    Verner65,
    /// Dormand-Prince 8(5,3) with dense output of order 7.
    Dop853,
    /// The stiff Rosenbrock method RODAS 4(3).
    Stiff,
    /// Automatic switching between `verner65` and `stiff` (LSODA-like).
    Auto,
}

impl MethodKind {
    /// All kinds, in the order they are documented.
    pub const ALL: [MethodKind; 4] = [Self::Verner65, Self::Dop853, Self::Stiff, Self::Auto];

    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Verner65 => "verner65",
            Self::Dop853 => "dop853",
            Self::Stiff => "stiff",
            Self::Auto => "auto",
        }
    }

    /// Parses a name as printed by [`MethodKind::name`].
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Constructs the method for states of size `N` and passes it to `visitor`.
    pub fn visit<const N: usize, V: MethodVisitor<N>>(self, visitor: V) -> V::Output {
        match self {
            Self::Verner65 => visitor.visit(Verner65::<N>::new()),
            Self::Dop853 => visitor.visit(Dop853::<N>::new()),
            Self::Stiff => visitor.visit(Rodas4::<N>::new()),
            Self::Auto => visitor.visit(Auto::<N>::new()),
        }
    }
}

impl std::fmt::Display for MethodKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Code that runs with a concretely typed method (see [`MethodKind::visit`]).
pub trait MethodVisitor<const N: usize> {
    /// What the visit returns.
    type Output;
    /// Runs with method `m`.
    fn visit<M: Method<N>>(self, m: M) -> Self::Output;
}
