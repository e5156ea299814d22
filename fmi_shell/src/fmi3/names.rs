//! The shell's messages in FMI 3.0 words.
//!
//! [`crate::instance::Instance`] serves both standards and names the FMI 2.0 function in
//! its messages ("fmi2GetReal: unknown value reference 99"). An FMI 3.0 instance's logger
//! rewrites them before they reach the importer, so a 3.0 user reads
//! "fmi3GetFloat64: unknown value reference 99". The rewriting runs only for a message that
//! is actually delivered, never on the stepping path.

/// FMI 2.0 words and their FMI 3.0 replacements, most specific first; the last rule maps
/// the functions whose name only changes prefix (`fmi2DoStep` → `fmi3DoStep`, …).
const RULES: &[(&str, &str)] = &[
    ("fmi2Instantiate", "fmi3InstantiateCoSimulation"),
    ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
    ("fmi2GetReal", "fmi3GetFloat64"),
    ("fmi2SetReal", "fmi3SetFloat64"),
    ("fmi2GetInteger", "fmi3GetInt32"),
    ("fmi2SetInteger", "fmi3SetInt32"),
    ("fmi2GetFMUstate", "fmi3GetFMUState"),
    ("fmi2SetFMUstate", "fmi3SetFMUState"),
    ("fmi2FreeFMUstate", "fmi3FreeFMUState"),
    ("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"),
    ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
    ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
    ("*FMUstate", "*FMUState"),
    ("'FMUstate'", "'FMUState'"),
    ("GUID", "instantiation token"),
    ("'stepComplete'", "'stepMode'"),
    ("argument 'vr' is NULL", "argument 'valueReferences' is NULL"),
    ("argument 'value' is NULL", "argument 'values' is NULL"),
    ("a Real variable", "a Float64 variable"),
    ("a Integer variable", "an Int32 variable"),
    ("a Real input", "a Float64 input"),
    ("not Real", "not Float64"),
    ("not Integer", "not Int32"),
    ("fmi2", "fmi3"),
];

/// `message` with every FMI 2.0 word replaced by its FMI 3.0 counterpart.
pub fn fmi3_message(message: &str) -> String {
    RULES.iter().fold(message.to_owned(), |m, (from, to)| m.replace(from, to))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmi2_words_become_fmi3_words() {
        assert_eq!(fmi3_message("fmi2GetReal: unknown value reference 9"), "fmi3GetFloat64: unknown value reference 9");
        assert_eq!(
            fmi3_message("fmi2SetInteger: value reference 1 ('tau') is a Real variable, not Integer"),
            "fmi3SetInt32: value reference 1 ('tau') is a Float64 variable, not Int32"
        );
        assert_eq!(
            fmi3_message("fmi2DoStep: illegal call sequence: not allowed in state 'stepComplete'"),
            "fmi3DoStep: illegal call sequence: not allowed in state 'stepMode'"
        );
        assert_eq!(
            fmi3_message("fmi2Instantiate: GUID '{x}' does not match"),
            "fmi3InstantiateCoSimulation: instantiation token '{x}' does not match"
        );
        assert_eq!(
            fmi3_message("x ('m') is a Integer variable, not Real"),
            "x ('m') is an Int32 variable, not Float64"
        );
        assert_eq!(fmi3_message("fmi2DeSerializeFMUstate: bad"), "fmi3DeserializeFMUState: bad");
        assert_eq!(
            fmi3_message("fmi2GetReal: argument 'vr' is NULL"),
            "fmi3GetFloat64: argument 'valueReferences' is NULL"
        );
        assert_eq!(fmi3_message("fmi2SetInteger: argument 'value' is NULL"), "fmi3SetInt32: argument 'values' is NULL");
        assert_eq!(fmi3_message("initialized at t = 0"), "initialized at t = 0");
    }
}
