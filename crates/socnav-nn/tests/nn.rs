//! Integration tests of the network toolkit: every operation's backward pass against
//! central finite differences, PyTorch's SGD rule, and safetensors round trips.

use socnav_nn::{Groups, Lstm, Matrix, Mlp, ParamSet, Sgd, SplitMix64, Tape, TensorFile, Var};
use std::sync::Arc;

fn random_matrix(rows: usize, cols: usize, rng: &mut SplitMix64) -> Matrix {
    Matrix::from_vec(
        rows,
        cols,
        (0..rows * cols)
            .map(|_| rng.next_f64() as f32 * 2.0 - 1.0)
            .collect(),
    )
}

/// Compares analytic gradients with central differences for up to 40 entries of every
/// parameter tensor.
fn check_gradients(params: &mut ParamSet, loss_of: &dyn Fn(&ParamSet) -> (f32, socnav_nn::Grads)) {
    let (_, grads) = loss_of(params);
    let mut rng = SplitMix64::new(99);
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for id in params.ids() {
        let n = params.get(id).len();
        for _ in 0..n.min(40) {
            let k = rng.below(n as u64) as usize;
            let orig = params.get(id).data[k];
            let analytic = grads.get(id).data[k] as f64;
            // A ReLU kink within eps of a pre-activation spoils a finite difference, so
            // the entry passes if the difference agrees at any of three step sizes.
            let mut err = f64::INFINITY;
            let mut numeric = 0.0;
            for eps in [1e-2f32, 1e-3, 3e-4] {
                params.get_mut(id).data[k] = orig + eps;
                let (lp, _) = loss_of(params);
                params.get_mut(id).data[k] = orig - eps;
                let (lm, _) = loss_of(params);
                params.get_mut(id).data[k] = orig;
                let n = (lp as f64 - lm as f64) / (2.0 * eps as f64);
                let e = (n - analytic).abs() / (n.abs() + analytic.abs()).max(1e-2);
                if e < err {
                    err = e;
                    numeric = n;
                }
            }
            worst = worst.max(err);
            checked += 1;
            assert!(
                err < 0.05,
                "{}[{k}]: numeric {numeric}, analytic {analytic}",
                params.name(id)
            );
        }
    }
    assert!(checked > 0);
    assert!(worst < 0.05);
}

#[test]
fn mlp_gradients_match_finite_differences() {
    let mut rng = SplitMix64::new(1);
    let mut params = ParamSet::new();
    let mlp = Mlp::new(&mut params, "mlp", 7, &[12, 9, 1], false, &mut rng);
    let x = random_matrix(16, 7, &mut rng);
    let target: Vec<f32> = (0..16).map(|i| (i as f32 * 0.3).sin()).collect();
    check_gradients(&mut params, &|p| {
        let mut tape = Tape::new(p);
        let xi = tape.input(x.clone());
        let y = mlp.forward(&mut tape, xi);
        let loss = tape.mse(y, target.clone());
        let mut g = p.zeros_like();
        tape.backward(loss, &mut g);
        (tape.value(loss).data[0], g)
    });
}

#[test]
fn attention_pooling_gradients_match_finite_differences() {
    // SARL's shape in miniature, with groups of different sizes: embed rows, mean per
    // group, score [embedding, mean], softmax per group, weighted sum, head on [self, pooled].
    let mut rng = SplitMix64::new(2);
    let mut params = ParamSet::new();
    let embed = Mlp::new(&mut params, "embed", 5, &[8, 6], true, &mut rng);
    let score = Mlp::new(&mut params, "score", 12, &[7, 1], false, &mut rng);
    let head = Mlp::new(&mut params, "head", 6 + 2, &[5, 1], false, &mut rng);
    let groups = Arc::new(Groups::from_sizes(&[1, 3, 2, 4]));
    let x = random_matrix(groups.rows(), 5, &mut rng);
    let firsts: Vec<Option<usize>> = (0..groups.batch())
        .map(|b| Some(groups.range(b).start))
        .collect();
    let target = vec![0.5, -0.2, 0.1, 0.9];
    check_gradients(&mut params, &|p| {
        let mut tape = Tape::new(p);
        let xi = tape.input(x.clone());
        let e = embed.forward(&mut tape, xi);
        let mean = tape.group_mean(e, &groups);
        let mean_rows = tape.broadcast(mean, &groups);
        let att_in = tape.concat(&[e, mean_rows]);
        let s = score.forward(&mut tape, att_in);
        let w = tape.group_softmax(s, &groups);
        let pooled = tape.group_weighted_sum(e, w, &groups);
        let first = tape.gather(xi, firsts.clone());
        let self_state = tape.slice(first, 0, 2);
        let joint = tape.concat(&[self_state, pooled]);
        let v = head.forward(&mut tape, joint);
        let loss = tape.mse(v, target.clone());
        let mut g = p.zeros_like();
        tape.backward(loss, &mut g);
        (tape.value(loss).data[0], g)
    });
}

#[test]
fn pairwise_preference_losses_match_finite_differences() {
    // The reward predictor's losses in miniature: scores per row, differences of gathered
    // pairs (state loss) and of group sums (segment loss), binary cross-entropy on logits.
    let mut rng = SplitMix64::new(5);
    let mut params = ParamSet::new();
    let f = Mlp::new(&mut params, "f", 4, &[6, 1], false, &mut rng);
    let x = random_matrix(9, 4, &mut rng);
    let segments = Arc::new(Groups::from_sizes(&[2, 3, 1, 3]));
    check_gradients(&mut params, &|p| {
        let mut tape = Tape::new(p);
        let xi = tape.input(x.clone());
        let score = f.forward(&mut tape, xi);
        let a = tape.gather(score, vec![Some(0), Some(3), Some(8)]);
        let b = tape.gather(score, vec![Some(5), Some(1), Some(2)]);
        let state_logits = tape.sub(a, b);
        let state = tape.bce_with_logits(state_logits, vec![1.0, 0.0, 1.0], 3.0);
        let sums = tape.group_sum(score, &segments);
        let sa = tape.gather(sums, vec![Some(0), Some(2)]);
        let sb = tape.gather(sums, vec![Some(1), Some(3)]);
        let seg_logits = tape.sub(sa, sb);
        let seg = tape.bce_with_logits(seg_logits, vec![0.0, 1.0], 2.0 / 0.5);
        let loss = tape.add(state, seg);
        let mut g = p.zeros_like();
        tape.backward(loss, &mut g);
        (tape.value(loss).data[0], g)
    });
}

#[test]
fn bce_with_logits_is_stable_and_matches_the_textbook_formula() {
    let params = ParamSet::new();
    let mut tape = Tape::new(&params);
    let z = tape.input(Matrix::from_vec(4, 1, vec![0.3, -2.0, 80.0, -80.0]));
    let loss = tape.bce_with_logits(z, vec![1.0, 0.0, 1.0, 0.0], 1.0);
    let sig = |z: f64| 1.0 / (1.0 + (-z).exp());
    let expected = -(sig(0.3)).ln() - (1.0 - sig(-2.0)).ln();
    // Saturated logits on the right side cost ~0, not NaN or infinity.
    assert!((tape.value(loss).data[0] as f64 - expected).abs() < 1e-5);
}

#[test]
fn lstm_gradients_match_finite_differences_with_front_padding() {
    let mut rng = SplitMix64::new(3);
    let mut params = ParamSet::new();
    let lstm = Lstm::new(&mut params, "lstm", 4, 6, &mut rng);
    let head = Mlp::new(&mut params, "mlp", 6, &[1], false, &mut rng);
    let steps: Vec<Matrix> = (0..3).map(|_| random_matrix(2, 4, &mut rng)).collect();
    // Sample 1 has only the last two elements: step 0 is padding for it.
    let masks: Vec<Matrix> = (0..3)
        .map(|t| {
            Matrix::from_vec(
                2,
                6,
                (0..12)
                    .map(|i| if t == 0 && i >= 6 { 0.0 } else { 1.0 })
                    .collect(),
            )
        })
        .collect();
    let target = vec![0.3, -0.4];
    check_gradients(&mut params, &|p| {
        let mut tape = Tape::new(p);
        let xs: Vec<Var> = steps.iter().map(|m| tape.input(m.clone())).collect();
        let ms: Vec<Var> = masks.iter().map(|m| tape.input(m.clone())).collect();
        let h = lstm.forward(&mut tape, &xs, Some(&ms));
        let v = head.forward(&mut tape, h);
        let loss = tape.mse(v, target.clone());
        let mut g = p.zeros_like();
        tape.backward(loss, &mut g);
        (tape.value(loss).data[0], g)
    });
}

#[test]
fn front_padding_mask_leaves_the_state_of_a_shorter_sequence_unchanged() {
    let mut rng = SplitMix64::new(4);
    let mut params = ParamSet::new();
    let lstm = Lstm::new(&mut params, "lstm", 3, 5, &mut rng);
    let a = random_matrix(1, 3, &mut rng);
    let b = random_matrix(1, 3, &mut rng);
    let mut tape = Tape::new(&params);
    let xa = tape.input(a.clone());
    let xb = tape.input(b.clone());
    let short = lstm.forward(&mut tape, &[xa, xb], None);
    let zero = tape.input(Matrix::zeros(1, 3));
    let m0 = tape.input(Matrix::zeros(1, 5));
    let m1 = tape.input(Matrix::from_vec(1, 5, vec![1.0; 5]));
    let padded = lstm.forward(&mut tape, &[zero, xa, xb], Some(&[m0, m1, m1]));
    assert_eq!(tape.value(short), tape.value(padded));
}

#[test]
fn sgd_momentum_follows_pytorchs_rule() {
    let mut params = ParamSet::new();
    let id = params.add("w", 1, 2, false);
    params.get_mut(id).data.copy_from_slice(&[1.0, -1.0]);
    let mut g = params.zeros_like();
    g.get_mut(id).data.copy_from_slice(&[0.5, 2.0]);
    let mut sgd = Sgd::new(&params, 0.1, 0.9);
    sgd.step(&mut params, &g); // v = g; p -= 0.1 g
    assert_eq!(params.get(id).data, vec![1.0 - 0.05, -1.0 - 0.2]);
    sgd.step(&mut params, &g); // v = 0.9 g + g = 1.9 g
    let expect = [0.95 - 0.1 * 1.9 * 0.5, -1.2 - 0.1 * 1.9 * 2.0];
    for (a, b) in params.get(id).data.iter().zip(expect) {
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
}

#[test]
fn safetensors_round_trip_is_bit_exact_and_rejects_bad_files() {
    let mut rng = SplitMix64::new(5);
    let mut params = ParamSet::new();
    let _ = Mlp::new(&mut params, "mlp1", 13, &[150, 100], true, &mut rng);
    let dir = std::env::temp_dir().join(format!("socnav-nn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("w.safetensors");
    let mut file = TensorFile::default();
    file.insert_params("", &params);
    file.metadata.insert("policy".into(), "test".into());
    file.save(&path).unwrap();

    let back = TensorFile::load(&path).unwrap();
    assert_eq!(back.metadata["policy"], "test");
    assert_eq!(back.tensors["mlp1.0.weight"].0, vec![150, 13]);
    assert_eq!(back.tensors["mlp1.0.bias"].0, vec![150]);
    let mut other = ParamSet::new();
    let _ = Mlp::new(
        &mut other,
        "mlp1",
        13,
        &[150, 100],
        true,
        &mut SplitMix64::new(6),
    );
    back.read_params("", &mut other, "w").unwrap();
    assert_eq!(params, other);

    let mut wrong = ParamSet::new();
    let _ = Mlp::new(&mut wrong, "mlp1", 13, &[150, 99], true, &mut rng);
    let err = back
        .read_params("", &mut wrong, "w.safetensors")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("mlp1.2.weight") && err.contains("shape"),
        "{err}"
    );

    let mut diverged = TensorFile::default();
    diverged.insert_params("", &params);
    diverged.tensors.get_mut("mlp1.2.bias").unwrap().1[7] = f32::NAN;
    let err = diverged
        .read_params("", &mut other, "w.safetensors")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("mlp1.2.bias") && err.contains("index 7") && err.contains("not finite"),
        "{err}"
    );

    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let err = TensorFile::load(&path).unwrap_err().to_string();
    assert!(err.contains("not a valid safetensors file"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
