base: &b {rho: 1000, g: 9.81}
env: {<<: *b, current_W: [0, 0, 0]}
