//! Airframe files: the shipped ones parse, and bad ones are rejected with the place
//! and what was expected.

use homeward_planner::sim::airframe::{AeroModel, NAVION_TOML, THESIS_PARAFOIL_TOML};
use homeward_planner::sim::{Airframe, AirframeError};

#[test]
fn shipped_thesis_parafoil_has_the_appendix_e_mass_and_geometry() {
    let af = Airframe::from_toml_str(THESIS_PARAFOIL_TOML).unwrap();
    assert_eq!(af.mass.mass_kg, 5.0);
    assert_eq!(af.geometry.area_m2, 0.79);
    assert_eq!(af.geometry.chord_m, 0.635);
    assert_eq!(af.geometry.span_m, 1.524);
    assert_eq!(
        (
            af.mass.ixx_kg_m2,
            af.mass.iyy_kg_m2,
            af.mass.izz_kg_m2,
            af.mass.ixz_kg_m2
        ),
        (0.423, 0.401, 0.0529, 0.0298)
    );
    assert!(matches!(af.aero, AeroModel::Tables(_)));
}

#[test]
fn shipped_navion_is_given_by_stability_derivatives() {
    let af = Airframe::from_toml_str(NAVION_TOML).unwrap();
    let AeroModel::Derivatives(d) = &af.aero else {
        panic!("navion should use the derivative model");
    };
    assert_eq!((d.Cm_alpha, d.Cm_q, d.Cn_beta), (-0.683, -9.96, 0.071));
}

#[test]
fn the_shipped_airframes_read_from_their_json_form_as_from_their_toml() {
    // The program reads the JSON build.rs writes; the TOML is what people edit.
    assert_eq!(
        Airframe::thesis_parafoil(),
        Airframe::from_toml_str(THESIS_PARAFOIL_TOML).unwrap()
    );
    assert_eq!(
        Airframe::navion(),
        Airframe::from_toml_str(NAVION_TOML).unwrap()
    );
}

#[test]
fn a_syntax_error_names_its_line() {
    let text = THESIS_PARAFOIL_TOML.replacen("mass_kg = 5.0", "mass_kg = = 5.0", 1);
    let line = text.lines().position(|l| l.contains("= = 5.0")).unwrap() + 1;
    match Airframe::from_toml_str(&text) {
        Err(AirframeError::Syntax { line: got, .. }) => assert_eq!(got, line),
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

#[test]
fn a_table_of_the_wrong_length_names_the_column_and_the_count() {
    let text = THESIS_PARAFOIL_TOML.replacen(
        "Cl_p = [-0.5, -0.5, -0.5, -0.5, -0.5, -0.5, -0.5, -0.5, -0.5]",
        "Cl_p = [-0.5, -0.5]",
        1,
    );
    let err = Airframe::from_toml_str(&text).unwrap_err();
    assert_eq!(
        err.to_string(),
        "airframe field `aero.Cl_p`: 9 values, one per aero.alpha_deg entry (got 2)"
    );
}

#[test]
fn a_negative_mass_is_rejected() {
    let text = THESIS_PARAFOIL_TOML.replacen("mass_kg = 5.0", "mass_kg = -5.0", 1);
    assert!(matches!(
        Airframe::from_toml_str(&text),
        Err(AirframeError::Invalid {
            field: "mass.mass_kg",
            ..
        })
    ));
}

#[test]
fn a_misspelt_key_is_rejected_rather_than_ignored() {
    let text = THESIS_PARAFOIL_TOML.replacen("CD_extra", "CD_extar", 1);
    assert!(matches!(
        Airframe::from_toml_str(&text),
        Err(AirframeError::Syntax { .. })
    ));
}
