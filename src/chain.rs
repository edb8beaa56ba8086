//! Chained setters for the option structs that are `#[non_exhaustive]` (so that a field can be
//! added without breaking users): `Limits::default().max_bytes(1 << 20)` builds one outside the
//! crate, where a struct expression cannot.

/// `chained!(Type { field: FieldType, … })`: for each field, `#[must_use] pub fn field(self, v)`
/// returning `Self` with that field set; `chained!(const Type { … })` makes them `const fn`
/// (for `Copy` types, whose old field values need no drop).
macro_rules! chained {
    (const $ty:ty { $($(#[$doc:meta])* $field:ident: $fty:ty),* $(,)? }) => {
        $(crate::chain::chained!(@one [const] $ty; $(#[$doc])* $field: $fty);)*
    };
    ($ty:ty { $($(#[$doc:meta])* $field:ident: $fty:ty),* $(,)? }) => {
        $(crate::chain::chained!(@one [] $ty; $(#[$doc])* $field: $fty);)*
    };
    (@one [$($constness:tt)?] $ty:ty; $(#[$doc:meta])* $field:ident: $fty:ty) => {
        impl $ty {
            $(#[$doc])*
            #[must_use]
            pub $($constness)? fn $field(mut self, $field: $fty) -> Self {
                self.$field = $field;
                self
            }
        }
    };
}

pub(crate) use chained;
