//! Argument parsing of `flipflow fit`: Prony orders and model lists.

use flipflow::cli::fit::parse_terms;
use flipflow::material::ModelKind;

#[test]
fn terms_accept_a_number_or_a_range_within_1_to_4() {
    assert_eq!(parse_terms("2").unwrap(), 2..=2);
    assert_eq!(parse_terms("1..4").unwrap(), 1..=4);
    assert_eq!(parse_terms("2..=3").unwrap(), 2..=3);
    for bad in ["0", "5", "3..2", "1..5", "x", "1..", ""] {
        assert!(parse_terms(bad).is_err(), "{bad}");
    }
}

#[test]
fn model_lists_parse_and_reject_unknown_names() {
    let k = ModelKind::parse_list("mr, nh,yeoh,ogden1,ogden2,ogden3,ab,mr").unwrap();
    assert_eq!(k, ModelKind::ALL.to_vec());
    let names: Vec<String> = k.iter().map(|m| m.name()).collect();
    assert_eq!(
        names,
        ["mr", "nh", "yeoh", "ogden1", "ogden2", "ogden3", "ab"]
    );
    let e = ModelKind::parse_list("mr,ogden7").unwrap_err();
    assert!(e.to_string().contains("ogden7"), "{e}");
    assert!(ModelKind::parse_list("neo").is_err());
}
