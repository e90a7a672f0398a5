use super::*;

#[test]
fn out_of_screen_is_bad_input() {
    let e = inspect(&Scene::figure1(), CardConfig::default(), 640, 0).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("outside"), "{e}");
    assert!(inspect(&Scene::figure1(), CardConfig::default(), 0, -1).is_err());
}
