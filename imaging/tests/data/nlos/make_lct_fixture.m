% Makes lct_fixture.mat: a small confocal scan and its LCT reconstruction by the published
% code's own operators (definePsf.m and resamplingOperator.m of O'Toole, Lindell, Wetzstein,
% as redistributed in github.com/chenyuege/C-NLOS-imaging-based-on-LCT, confocal_nlos_code/),
% following steps 1-4 of its cnlos_reconstruction.m with K = 0 (no downsampling), no z_trim,
% snr = 0.8, not diffuse.
%
% Run under GNU Octave 7 with the published code's folder on the path:
%   LCT_CODE=/path/to/confocal_nlos_code octave --no-gui --eval \
%     "addpath(getenv('LCT_CODE')); run('make_lct_fixture.m')"
% The input is deterministic (no random numbers): three point-like returns on a weak
% background, written with the reconstruction as MAT v6 (uncompressed), which clip reads.

N = 8; M = 64; width = 0.01; bin_resolution = 4e-12; c = 3e8; snr = 0.8;
range = M .* c .* bin_resolution;
rect_data = zeros(N, N, M);
for i1 = 1:N
  for i2 = 1:N
    for t = 1:M
      rect_data(i1, i2, t) = mod(i1 * 7 + i2 * 13 + t * 5, 11) / 11;
    end
  end
end
rect_data(3, 5, 20) += 40; rect_data(6, 2, 35) += 25; rect_data(4, 4, 50) += 30;

psf = definePsf(N, M, width ./ range);
fpsf = fftn(psf);
invpsf = conj(fpsf) ./ (abs(fpsf).^2 + 1 ./ snr);
[mtx, mtxi] = resamplingOperator(M);
data = permute(rect_data, [3 2 1]);
grid_z = repmat(linspace(0, 1, M)', [1 N N]);
data = data .* (grid_z.^2);
tdata = zeros(2 .* M, 2 .* N, 2 .* N);
tdata(1:end ./ 2, 1:end ./ 2, 1:end ./ 2) = reshape(mtx * data(:, :), [M N N]);
tvol = ifftn(fftn(tdata) .* invpsf);
tvol = tvol(1:end ./ 2, 1:end ./ 2, 1:end ./ 2);
vol = reshape(mtxi * tvol(:, :), [M N N]);
vol = max(real(vol), 0);   % [t, dim2, dim1], before the display flip
save('-v6', 'lct_fixture.mat', 'rect_data', 'width', 'vol');
