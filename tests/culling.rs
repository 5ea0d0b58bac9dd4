//! Draw culling changes no pixel: the fortress from its hall and its courtyard, every effect
//! on, with culling and without, gives the same image exactly, while the G-buffer draws fewer
//! meshes in each view and the shadow map fewer casters where its box leaves some out.

mod common;

use common::{assert_no_validation_messages, small_render};
use yamidama::app::headless::render;

#[test]
fn culled_frames_equal_unculled_ones_with_fewer_draws() {
    let fortress = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/fortress.toml");
    let mut casters_culled = false;
    for camera in ["camera=0,2.2,-3,1.5,2.6,-30", "camera=0,2,12,0,2.5,-5"] {
        let shot = |culling: &str| {
            let mut args = small_render(128, 72);
            args.scene = Some(fortress.to_string());
            args.frames = 2;
            args.settings.apply(camera).unwrap();
            args.settings.apply(&format!("draw_culling={culling}")).unwrap();
            let out = render(&args, &[]).expect("render");
            assert_no_validation_messages(&out.stats, &out.validation_messages);
            out
        };
        let (on, off) = (shot("on"), shot("off"));
        assert_eq!(on.image.as_raw(), off.image.as_raw(), "{camera}: culling changed pixels");
        let total = on.stats.draws;
        assert_eq!((off.stats.draws_drawn, off.stats.shadow_casters_drawn), (total, total));
        assert!(on.stats.draws_drawn < total, "{camera}: {} of {total} drawn", on.stats.draws_drawn);
        // The sun's map covers 40 m around the view: from the hall it can hold every caster.
        assert!(on.stats.shadow_casters_drawn <= total);
        eprintln!("{camera}: {} of {total} drawn, {} casters", on.stats.draws_drawn, on.stats.shadow_casters_drawn);
        casters_culled |= on.stats.shadow_casters_drawn < total;
        assert!(on.stats.draws_drawn > 0 && on.stats.shadow_casters_drawn > 0);
    }
    assert!(casters_culled, "no view culled a single caster");
}
