//! Empty: the game drawn as text is `socnav_goal::game_scene::scene`, which `socnav play`
//! calls. Left only for its `mod` line in `main.rs`; delete both together.
