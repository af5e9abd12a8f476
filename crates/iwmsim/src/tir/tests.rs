//! The property-file reader: syntax, units, defaults, warnings and errors.

use super::*;
use iwmsim_core::tire::mf::MfVersion;

/// A small MF 6.1 file in millimetres, kilonewtons, degrees and bar, written in every comment
/// style, with keys out of order and in lower case, a table section, a section the reader
/// does not know, an unknown key and a key given twice.
const FILE: &str = "\
! : FILE_TYPE : tir
$ the tyre of the reader's tests (made up)
[MDI_HEADER]
FILE_TYPE                = 'tir'
! : COMMENT : written by hand
[UNITS]
LENGTH                   = 'mm'            $ millimetres
FORCE                    = 'kN'
ANGLE                    = 'deg'
MASS                     = 'kg'
TIME                     = 'second'
PRESSURE                 = 'bar'
[MODEL]
FITTYP                   = 61              $Magic Formula version
PROPERTY_FILE_FORMAT     = 'MF61 $ not a comment'
TYRESIDE                 = 'LEFT'
USE_MODE                 = 14
LONGVL                   = 16700           $ mm/s
[DIMENSION]
UNLOADED_RADIUS          = 310.0
[SHAPE]
{radial width}
 1.0    0.0
 0.9    1.0
[OPERATING_CONDITIONS]
NOMPRES                  = 2.2
[VERTICAL]
vertical_stiffness       = 200             ! kN/mm
FNOMIN                   = 4.0
[SLIP_ANGLE_RANGE]
ALPMAX                   = 30
[VERTICAL_FORCE_RANGE]
FZMAX                    = 1.0D+01
[GOODYEAR]
CONSTRUCTION             = 'X1'
PDX1                     = 99
[LONGITUDINAL_COEFFICIENTS]
PDX1                     = 1.2
PKX1                     = 25
PCX1                     = 1.6
PKX2                     = -2
PKX2                     = -2.5
PXX9                     = 3
";

fn read(text: &str) -> Result<TireFile> {
    parse_tir(text, "test.tir")
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs()
}

/// Each value converted by its dimension: lengths from mm, forces from kN, the slip-angle
/// limit from degrees, a stiffness from kN/mm, a speed from mm/s, the pressure from bar.
#[test]
fn values_are_converted_to_si_by_the_files_units() {
    let t = read(FILE).unwrap();
    let c = &t.tire.c;
    assert_eq!(t.tire.version, MfVersion::Mf61);
    for (name, got, want) in [
        ("UNLOADED_RADIUS", c.UNLOADED_RADIUS, 0.31),
        ("FNOMIN", c.FNOMIN, 4000.0),
        ("FZMAX", c.FZMAX, 10_000.0),
        ("ALPMAX", c.ALPMAX, 30f64.to_radians()),
        ("VERTICAL_STIFFNESS", c.VERTICAL_STIFFNESS, 200e6),
        ("LONGVL", c.LONGVL, 16.7),
        ("NOMPRES", c.NOMPRES, 2.2e5),
        ("INFLPRES = NOMPRES", c.INFLPRES, 2.2e5),
        ("PKX1 (a pure number)", c.PKX1, 25.0),
    ] {
        assert!(close(got, want), "{name}: {got} vs {want}");
    }
}

/// Without a PRESSURE unit, pressures are FORCE per LENGTH²: 0.22 N/mm² is 2.2 bar.
#[test]
fn the_pressure_unit_defaults_to_force_per_area() {
    let text = FILE
        .replace("PRESSURE                 = 'bar'\n", "")
        .replace("FORCE                    = 'kN'", "FORCE = 'newton'")
        .replace("NOMPRES                  = 2.2", "NOMPRES = 0.22");
    let t = read(&text).unwrap();
    assert!(close(t.tire.c.NOMPRES, 2.2e5), "{}", t.tire.c.NOMPRES);
}

/// Comments in `$` and `!`, a `$` inside quotes, the header's comments, lower-case keys, the
/// table and the unknown section skipped (its PDX1 does not reach the tyre), the later of two
/// values kept, and one warning per thing passed over, each naming its line.
#[test]
fn syntax_comments_and_warnings() {
    let t = read(FILE).unwrap();
    assert_eq!(t.tyre_side.as_deref(), Some("LEFT"));
    assert_eq!(t.use_mode, Some(14.0));
    assert_eq!(t.tire.c.PDX1, 1.2, "[GOODYEAR]'s PDX1 is not read");
    assert_eq!(t.tire.c.PKX2, -2.5, "the later value");
    assert_eq!(t.header, ["! : FILE_TYPE : tir", "$ the tyre of the reader's tests (made up)", "! : COMMENT : written by hand"]);
    assert_eq!(t.warnings.len(), 3, "{:#?}", t.warnings);
    assert!(t.warnings[0].starts_with("line 34: section [GOODYEAR] is not part"), "{}", t.warnings[0]);
    assert!(t.warnings[1].starts_with("line 42: PKX2 again (first on line 41)"), "{}", t.warnings[1]);
    assert!(t.warnings[2].starts_with("line 43: PXX9 in [LONGITUDINAL_COEFFICIENTS] is not a key"), "{}", t.warnings[2]);
}

/// A key the file leaves out takes its default and is listed; one it gives is not.
#[test]
fn missing_coefficients_take_their_defaults_and_are_listed() {
    let t = read(FILE).unwrap();
    assert!(t.defaulted.contains(&"PEX1") && t.defaulted.contains(&"LMUX") && t.defaulted.contains(&"PKY4"));
    assert!(!t.defaulted.contains(&"PCX1") && !t.defaulted.contains(&"FNOMIN"));
    assert_eq!((t.tire.c.PEX1, t.tire.c.LMUX, t.tire.c.PKY4), (0.0, 1.0, 2.0));
    assert_eq!(t.defaulted.len(), MF_KEYS.len() - 12, "{} given", MF_KEYS.len() - t.defaulted.len());
}

fn error_of(text: &str) -> (Option<usize>, String, String) {
    match read(text) {
        Err(Error::Tire { file, line, key, message }) => {
            assert_eq!(file, "test.tir");
            (line, key, message)
        }
        other => panic!("expected a tyre-file error, got {other:?}"),
    }
}

/// Each error names the line and the key: a wrong FITTYP, a value that is not a number, a
/// line without `=`, an unknown unit, a string where a number belongs; a missing section or
/// FNOMIN names what is missing.
#[test]
fn bad_files_get_errors_naming_the_line_and_the_key() {
    let (line, key, m) = error_of(&FILE.replace("FITTYP                   = 61", "FITTYP = 7"));
    assert_eq!((line, key.as_str()), (Some(14), "FITTYP"));
    assert!(m.contains("FITTYP = 7: allowed are 6, 21 or 52 (MF 5.2), 61"), "{m}");
    let (line, key, m) = error_of(&FILE.replace("PCX1                     = 1.6", "PCX1 = 1.6.2"));
    assert_eq!((line, key.as_str()), (Some(40), "PCX1"));
    assert!(m.contains("`1.6.2` is neither a number nor a quoted string"), "{m}");
    let (line, _, m) = error_of(&FILE.replace("PCX1                     = 1.6", "PCX1 1.6"));
    assert_eq!(line, Some(40));
    assert!(m.contains("expected `KEY = value`"), "{m}");
    let (line, key, m) = error_of(&FILE.replace("'mm'", "'furlong'"));
    assert_eq!((line, key.as_str()), (Some(7), "LENGTH"));
    assert!(m.contains("LENGTH = 'furlong': allowed are meter"), "{m}");
    let (line, key, m) = error_of(&FILE.replace("PKX1                     = 25", "PKX1 = 'stiff'"));
    assert_eq!((line, key.as_str()), (Some(39), "PKX1"));
    assert!(m.contains("must be a number"), "{m}");
    let (line, _, m) = error_of(&FILE.replace("[VERTICAL]", "[VERTICALS]"));
    assert_eq!(line, None);
    assert!(m.contains("no [VERTICAL] section"), "{m}");
    let (_, key, _) = error_of(&FILE.replace("FNOMIN                   = 4.0", ""));
    assert_eq!(key, "FNOMIN");
    let (line, key, m) = error_of(&FILE.replace("UNLOADED_RADIUS          = 310.0", "UNLOADED_RADIUS = -3"));
    assert_eq!((line, key.as_str()), (Some(20), "UNLOADED_RADIUS"));
    assert!(m.contains("must be above zero"), "{m}");
    let e = read(&FILE.replace("FITTYP                   = 61", "")).unwrap_err().to_string();
    assert!(e.starts_with("tyre file test.tir: no FITTYP"), "{e}");
}

/// A PAC2002 file without FITTYP is MF 5.2, as the ADAMS solvers read it.
#[test]
fn a_pac2002_file_is_mf52() {
    let text = FILE
        .replace("FITTYP                   = 61              $Magic Formula version\n", "")
        .replace("'MF61 $ not a comment'", "'PAC2002'");
    assert_eq!(read(&text).unwrap().tire.version, MfVersion::Mf52);
}
