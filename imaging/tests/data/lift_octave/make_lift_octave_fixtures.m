% Reference fixtures for clip's LIFT pipeline, made with the authors' own code under GNU Octave.
%
% Usage (from any folder; LIFT's code stays outside the repository):
%   octave --no-gui make_lift_octave_fixtures.m LIFT_DIR DATA_DIR OUT_DIR [fixtures|full]
%     LIFT_DIR  a checkout of Computational-Imaging-Hub/LIFT (HEAD 73e4e23 was used)
%     DATA_DIR  ../shared/data/lift
%     OUT_DIR   where the fixtures are written
%     mode      'fixtures' (default): rectified rows and resampled bands only (seconds);
%               'full': also the 30-iteration FISTA wall cube of LetterN (minutes), its timings,
%               and the frames stored as fixtures.
%
% Needs Debian's octave, octave-image, octave-signal. What differs from LIFT_NLOS_VOL_Recon.m,
% and why:
%  * Octave has no imwarp: the rectification evaluates the sidecar's inverse polynomial map
%    (DATA.md 1.3) itself and samples the raw image bilinearly with interp2 on a copy padded by
%    one zero pixel (zero fill outside the raw image).
%  * The GPU path is replaced by LIFT's CPU operators RF_CylArray/RT_CylArray (imrotate bilinear
%    'crop', which also zero the inscribed circle's outside), and the 'gpuArray' arguments in
%    Solver_PlugPlay_FISTA.m and power_iter_cube.m are removed in a temporary copy.
%  * Octave's resample (signal 1.4.3) designs its Kaiser filter for 60 dB (half-length
%    ceil(52 / (28.714 fc / 10)), beta 5.653), not MATLAB's 10*max(p,q) taps with beta 5.
%  * rand is seeded, so the power iteration is repeatable.
args = argv();
if numel(args) < 3
  error('usage: make_lift_octave_fixtures.m LIFT_DIR DATA_DIR OUT_DIR [fixtures|full]');
end
lift_dir = args{1}; data_dir = args{2}; out_dir = args{3};
mode = 'fixtures'; if numel(args) >= 4, mode = args{4}; end
pkg load image; pkg load signal;
rand('seed', 1); rand('state', 1);
work = tempname(); mkdir(work);
files = {'RF_CylArray.m', 'RT_CylArray.m', 'Solver_PlugPlay_FISTA.m', 'power_iter_cube.m', ...
         'prox_l1_GPU.m', 'norm1.m', 'nlos_unwarp.m', 'imcrop_local.m'};
for k = 1:numel(files)
  src = fileread(fullfile(lift_dir, files{k}));
  src = strrep(src, ',''gpuArray''', '');
  fid = fopen(fullfile(work, files{k}), 'w'); fwrite(fid, src); fclose(fid);
end
addpath(work);
if ~exist(out_dir, 'dir'), mkdir(out_dir); end

name = 'LetterN';
s = load(fullfile(data_dir, 'nlos', ['raw_data_' name '.mat']));
tf = jsondecode(fileread(fullfile(data_dir, 'nlos', ['raw_data_' name '.streak_tform.json'])));
t = tf.transforms.streak_tform;
C = s.Calib_Res; image_t = s.image_t;
[nr, nc] = size(image_t);
[X, Y] = meshgrid(1:nc, 1:nr);
xy = t.normTransformXY.isotropic_form; uv = t.normTransformUV.isotropic_form;
xn = (X - xy.cx) / xy.s; yn = (Y - xy.cy) / xy.s;
m = {ones(size(xn)), xn, yn, xn .* yn, xn .^ 2, yn .^ 2};
un = zeros(size(xn)); vn = zeros(size(xn));
for k = 1:6, un = un + t.A(k) * m{k}; vn = vn + t.B(k) * m{k}; end
U = uv.s * un + uv.cx; V = uv.s * vn + uv.cy;
padded = zeros(nr + 2, nc + 2); padded(2:end-1, 2:end-1) = image_t;
rect = interp2(padded, U + 1, V + 1, 'linear', 0);
rows = 301:304;
dlmwrite(fullfile(out_dir, 'LetterN_rectified_rows_301_304.txt'), rect(rows, :), 'delimiter', ' ', 'precision', '%.17g');

% fx_LIFT_ReconVOL.m, CPU path
sub_img_cnt = round(C.sub_img_cnt); Reg_Size = C.Reg_Size;
angle = 90 - C.Angle; N_angle = numel(angle);
N_img = round(Reg_Size / 2) * 2;
crop_half = round(N_img / sqrt(2) / 2); cnt_img = round((N_img + 1) / 2);
pad = single(zeros(nr, nc + 200)); pad(:, 101:end-100) = rect;
sub_img_cnt = sub_img_cnt + 100;
img = norm1(pad);
meas = zeros(nr, N_img, N_angle);
for k = 1:N_angle
  h = floor(0.5 * Reg_Size ./ cos(deg2rad(angle(k))));
  if mod(h, 2) == 1, h = h + 1; end
  band = img(:, sub_img_cnt(k) - h : h + sub_img_cnt(k) - 1);
  meas(:, :, k) = resample(band.', N_img, h * 2).';
end
for k = [1 4 7]
  dlmwrite(fullfile(out_dir, sprintf('LetterN_band%d_rows_301_304.txt', k)), meas(rows, :, k), 'delimiter', ' ', 'precision', '%.17g');
end

% LIFT's CPU forward model on two 64 x 64 frames (a uniform random one and two Gaussian blobs),
% with LetterN's angles: the model-correspondence fixture.
n = 64; rand('seed', 2); rand('state', 2);
frame_rand = rand(n, n);
[Xg, Yg] = meshgrid(1:n, 1:n);
frame_blobs = exp(-((Xg - 30).^2 + (Yg - 22).^2) / (2 * 4^2)) + 0.5 * exp(-((Xg - 38).^2 + (Yg - 42).^2) / (2 * 6^2));
lines = RF_CylArray(cat(3, frame_rand, frame_blobs), angle);
dlmwrite(fullfile(out_dir, 'model_frame_random_64.txt'), frame_rand, 'delimiter', ' ', 'precision', '%.17g');
dlmwrite(fullfile(out_dir, 'model_frame_blobs_64.txt'), frame_blobs, 'delimiter', ' ', 'precision', '%.17g');
dlmwrite(fullfile(out_dir, 'model_lines_random_64.txt'), lines(:, :, 1), 'delimiter', ' ', 'precision', '%.17g');
dlmwrite(fullfile(out_dir, 'model_lines_blobs_64.txt'), lines(:, :, 2), 'delimiter', ' ', 'precision', '%.17g');

if strcmp(mode, 'full')
  b = permute(meas, [2 3 1]);
  Nt = nr;
  A = @(x) RF_CylArray(x, angle);
  AT = @(x) RT_CylArray(x, angle, N_img, Nt);
  tic; L0 = power_iter_cube(A, AT, zeros(N_img, N_img, Nt)); t_power = toc;
  opt.tol = 1e-4; opt.maxiter = 30; opt.lambda = 0.1; opt.lambda_l1 = 0.1; opt.vis = -1;
  opt.denoiser = 'Prox_l1_GPU'; opt.step = L0; opt.monotone = 1; opt.POScond = true;
  tic; x = Solver_PlugPlay_FISTA(A, AT, b, zeros(N_img, N_img, Nt), opt); t_fista = toc;
  cube = norm1(imcrop_local(x, cnt_img, crop_half));
  fid = fopen(fullfile(out_dir, 'LetterN_octave_cube_125x125x1016_f32_colmajor.bin'), 'w');
  fwrite(fid, single(cube), 'single'); fclose(fid);
  fid = fopen(fullfile(out_dir, 'LetterN_octave_timings.json'), 'w');
  fprintf(fid, '{"power_iteration_s": %.3f, "fista_30_s": %.3f, "L0": %.17g, "octave": "%s"}\n', t_power, t_fista, L0, version());
  fclose(fid);
  dlmwrite(fullfile(out_dir, 'LetterN_octave_time_sum.txt'), sum(cube, 3), 'delimiter', ' ', 'precision', '%.9g');
  [~, peak] = max(squeeze(sum(sum(cube, 1), 2)));
  dlmwrite(fullfile(out_dir, 'LetterN_octave_peak_frame.txt'), [peak, zeros(1, size(cube, 2) - 1); cube(:, :, peak)], 'delimiter', ' ', 'precision', '%.9g');
end
