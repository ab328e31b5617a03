//! E004: a controller's name becomes a type name in every backend's
//! language (Rust today, C next), so it must be an identifier there that no
//! keyword, primitive type or reserved name takes.

/// Rust's strict and reserved keywords (2021 edition) and its path roots.
const RUST_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub",
    "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
];

/// Rust's primitive types: a struct of that name would shadow the `f64`
/// the generated code is written in.
const RUST_PRIMITIVES: &[&str] = &[
    "bool", "char", "str", "i8", "i16", "i32", "i64", "i128", "isize", "u8", "u16", "u32", "u64",
    "u128", "usize", "f16", "f32", "f64", "f128",
];

/// C's keywords, C89 to C23 (no spec name may be one; the C backend
/// renames a value so named).
pub const C_KEYWORDS: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "alignas",
    "alignof",
    "bool",
    "constexpr",
    "false",
    "nullptr",
    "static_assert",
    "thread_local",
    "true",
    "typeof",
    "typeof_unqual",
    "_Alignas",
    "_Alignof",
    "_Atomic",
    "_BitInt",
    "_Bool",
    "_Complex",
    "_Decimal128",
    "_Decimal32",
    "_Decimal64",
    "_Generic",
    "_Imaginary",
    "_Noreturn",
    "_Static_assert",
    "_Thread_local",
];

/// Why `name` cannot be a controller's type name, if it cannot.
pub(crate) fn type_name_problem(name: &str) -> Option<String> {
    let mut chars = name.chars();
    let ident = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ident || name == "_" {
        return Some("not an ASCII identifier (a letter, then letters, digits or `_`)".into());
    }
    let in_list = |list: &[&str]| list.contains(&name);
    if in_list(RUST_KEYWORDS) {
        return Some("a Rust keyword".into());
    }
    if in_list(RUST_PRIMITIVES) {
        return Some("a Rust primitive type".into());
    }
    if in_list(C_KEYWORDS) {
        return Some("a C keyword".into());
    }
    let mut rest = name.chars().skip(1);
    if name.starts_with('_')
        && rest
            .next()
            .is_some_and(|c| c == '_' || c.is_ascii_uppercase())
    {
        return Some("reserved in C (`__` or `_` and a capital letter)".into());
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_of_either_language_and_reserved_names_are_refused() {
        for bad in [
            "fn", "Self", "f64", "int", "struct", "_Bool", "__x", "_X", "_",
        ] {
            assert!(type_name_problem(bad).is_some(), "{bad}");
        }
        for good in ["AerosondeFsmc", "fsmc", "_x", "Controller2", "x_"] {
            assert_eq!(type_name_problem(good), None, "{good}");
        }
    }
}
