% Reference ARX coefficients (arx) and poles and fits of GNU Octave's n4sid (control package, SLICOT IB01AD/IB01BD) on the
% shared DC-motor recording, prepared as digitus-ident does: first 2/3 identification, last 1/3
% validation, the means removed from each part. The constants in tests/ident/test_n4sid.cpp
% and test_methods.cpp come from this script (Octave 7.3.0, octave-control 3.4.0, Debian bookworm):
%   apt-get install octave octave-control
%   octave-cli -q tests/ident/reference/octave_dcmotor.m
% Octave's default horizon for a given order n is s = min(2n, n+10) block rows.
pkg load control
d = csvread('../shared/data/dcmotor_prbs_open_exp.csv', 1, 0);
u = d(:, 2); y = d(:, 3); N = rows(d); n1 = floor(2 / 3 * N);
ui = u(1:n1) - mean(u(1:n1)); yi = y(1:n1) - mean(y(1:n1));
uv = u(n1+1:end) - mean(u(n1+1:end)); yv = y(n1+1:end) - mean(y(n1+1:end));
nrmse = @(y, ys) 100 * (1 - norm(y - ys) / norm(y - mean(y)));
for n = 1:4
  sys = n4sid(iddata(yi, ui, 0.02), n);
  [a, b, c, dd] = ssdata(sys);
  ys = lsim(sys, uv, [], zeros(n, 1));
  % estimated initial state on the validation data (free responses C A^k, least squares)
  F = zeros(numel(yv), n); x = eye(n);
  for k = 1:numel(yv) F(k, :) = c * x; x = a * x; end
  x0 = F \ (yv - ys);
  printf('n=%d s=%d fit_val_zero=%.3f fit_val_x0=%.3f D=%.6g poles=%s\n', n, min(2*n, n+10), ...
         nrmse(yv, ys), nrmse(yv, ys + F * x0), dd, mat2str(sort(eig(a)).', 15));
end
% ARX na = 2, nb = 2: Octave's arx has one sample of delay, digitus's --nk 1.
sys = arx(iddata(yi, ui, 0.02), 'na', 2, 'nb', 2);
[num, den] = tfdata(sys);
printf('arx num=%s den=%s\n', mat2str(num{1, 1}, 17), mat2str(den{1, 1}, 17));
