// Loads envquad's .gltf (KHR_lights_punctual lights + EXT_lights_image_based) with
// @babylonjs/loaders' glTF loader under the NullEngine (no GPU, no DOM), in a right-handed
// scene (glTF's frame, no __root__ flip), and prints one JSON object: every DirectionalLight
// (world direction of travel, diffuse, intensity) and the environment texture the
// EXT_lights_image_based loader made (size, level, lodGenerationScale, mips × faces, its
// sphericalPolynomial's preScaledHarmonics evaluated as the PBR shader does at 6 normals),
// plus Babylon's own CubeMapToSphericalPolynomialTools run on the decoded mip 0 faces.
//
// The loader hands the PNG bytes to RawCubeTexture.updateRGBDAsync, which decodes them with
// the engine's image decoder (a DOM Image / createImageBitmap); node has none. So this script
// replaces only that method (and the NullEngine's createRawCubeTexture, which needs a WebGL
// context: an InternalTexture of the same size and kind stands in): it records what the loader passes (the images per mip and face,
// the sphericalPolynomial it built from irradianceCoefficients × intensity, the
// lodGenerationScale) and decodes the PNGs itself (node:zlib; RGBD as Babylon's fromRGBD:
// rgb^2.2 / a). Used by test_gltf.py.
//
//   node gltf_babylon_check.mjs FILE.gltf   (CONSUMERS_NODE_MODULES = node_modules)

import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { inflateSync } from 'node:zlib';

const nm = process.env.CONSUMERS_NODE_MODULES;
if (!nm) throw new Error('CONSUMERS_NODE_MODULES is not set');
const B = await import(pathToFileURL(join(nm, '@babylonjs', 'core', 'index.js')).href);
await import(pathToFileURL(join(nm, '@babylonjs', 'loaders', 'glTF', 'index.js')).href);
const pkg = JSON.parse(readFileSync(join(nm, '@babylonjs', 'loaders', 'package.json'), 'utf8'));
const text = readFileSync(process.argv[2], 'utf8');

// An 8-bit RGBA, non-interlaced PNG (what envquad writes) to RGBA bytes.
function decodePng(buf) {
  buf = Buffer.from(buf.buffer ? new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength) : buf);
  let pos = 8, width = 0, height = 0, idat = [];
  while (pos < buf.length) {
    const len = buf.readUInt32BE(pos), type = buf.toString('latin1', pos + 4, pos + 8);
    const data = buf.subarray(pos + 8, pos + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0); height = data.readUInt32BE(4);
      if (data[8] !== 8 || data[9] !== 6 || data[12] !== 0) throw new Error(`not 8-bit RGBA non-interlaced: depth ${data[8]} colour ${data[9]}`);
    } else if (type === 'IDAT') idat.push(data);
    pos += 12 + len;
  }
  const raw = inflateSync(Buffer.concat(idat)), bpp = 4, stride = width * bpp;
  const out = new Uint8Array(width * height * bpp);
  for (let y = 0; y < height; y++) {
    const f = raw[y * (stride + 1)], line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; x++) {
      const a = x >= bpp ? out[y * stride + x - bpp] : 0, b = y > 0 ? out[(y - 1) * stride + x] : 0, c = x >= bpp && y > 0 ? out[(y - 1) * stride + x - bpp] : 0;
      let p = line[x];
      if (f === 1) p += a; else if (f === 2) p += b; else if (f === 3) p += (a + b) >> 1;
      else if (f === 4) { const pa = Math.abs(b - c), pb = Math.abs(a - c), pc = Math.abs(a + b - 2 * c); p += pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
      out[y * stride + x] = p & 255;
    }
  }
  return { width, height, rgba: out };
}
const fromRGBD = (rgba) => {
  const n = rgba.length / 4, f = new Float32Array(n * 3);
  for (let i = 0; i < n; i++) for (let k = 0; k < 3; k++) f[3 * i + k] = Math.pow(rgba[4 * i + k] / 255, 2.2) / (rgba[4 * i + 3] / 255);
  return f;
};

let captured = null;
B.RawCubeTexture.prototype.updateRGBDAsync = async function (data, sphericalPolynomial, lodScale, lodOffset) {
  captured = { data, lodScale, lodOffset };
  this.sphericalPolynomial = sphericalPolynomial;
};

const engine = new B.NullEngine();
engine.createRawCubeTexture = function (data, size, format, type, generateMipMaps, invertY, samplingMode) {
  const t = new B.InternalTexture(this, B.InternalTextureSource.CubeRaw);
  Object.assign(t, { isCube: true, format, type, generateMipMaps, invertY, samplingMode, width: size, height: size, baseWidth: size, baseHeight: size, isReady: true });
  return t;
};
const scene = new B.Scene(engine);
scene.useRightHandedSystem = true;
await B.SceneLoader.AppendAsync('', 'data:' + text, scene, null, '.gltf');
for (const m of scene.transformNodes) m.computeWorldMatrix(true);
const v3 = (v) => [v.x, v.y, v.z];
const c3 = (c) => [c.r, c.g, c.b];
const lights = [];
for (const l of scene.lights) {
  if (l.getClassName() !== 'DirectionalLight') continue;
  l.computeWorldMatrix(true);
  const travel = B.Vector3.TransformNormal(l.direction, l.getWorldMatrix()).normalize();
  lights.push({ name: l.name, travel: v3(travel), diffuse: c3(l.diffuse), intensity: l.intensity });
}
const normals = [[0, 1, 0], [0, -1, 0], [1, 0, 0], [0, 0, 1], [0.6, 0, -0.8], [0, 0.6, 0.8]];
// The PBR shader's SPHERICAL_HARMONICS branch on preScaledHarmonics (harmonicsFunctions computeEnvironmentIrradiance).
const evalPre = (pre, [x, y, z]) => {
  const t = [1, y, z, x, y * x, y * z, 3 * z * z - 1, z * x, x * x - y * y];
  const ls = [pre.l00, pre.l1_1, pre.l10, pre.l11, pre.l2_2, pre.l2_1, pre.l20, pre.l21, pre.l22];
  return [0, 1, 2].map((k) => ls.reduce((s, l, i) => s + [l.x, l.y, l.z][k] * t[i], 0));
};
const harmonicsArray = (h) => [h.l00, h.l1_1, h.l10, h.l11, h.l2_2, h.l2_1, h.l20, h.l21, h.l22].map(v3);
let env = null;
const tex = scene.environmentTexture;
if (tex) {
  const sp = tex.sphericalPolynomial;
  env = {
    className: tex.getClassName(), name: tex.name, size: tex.getSize().width, level: tex.level, isCube: tex.isCube,
    lodGenerationScale: captured && captured.lodScale,
    mips: captured ? captured.data.map((faces) => faces.length) : null,
    normals, irradianceOverPi: sp ? normals.map((n) => evalPre(sp.preScaledHarmonics, n)) : null,
  };
  if (captured) {
    const decoded = captured.data.map((faces) => faces.map((bytes) => decodePng(bytes)));
    env.mipSizes = decoded.map((faces) => faces.map((f) => [f.width, f.height]));
    const m0 = decoded[0].map((f) => fromRGBD(f.rgba));
    const info = { size: decoded[0][0].width, right: m0[0], left: m0[1], up: m0[2], down: m0[3], front: m0[4], back: m0[5], format: 4, type: 1, gammaSpace: false };
    B.CubeMapToSphericalPolynomialTools.MAX_HDRI_VALUE = 1e30;
    const fromFaces = B.CubeMapToSphericalPolynomialTools.ConvertCubeMapToSphericalPolynomial(info);
    // Babylon's own SH of the decoded mip 0 (Lambertian radiance, signed basis), × the texture's level.
    env.mip0IrradianceOverPi = normals.map((n) => evalPre(fromFaces.preScaledHarmonics, n).map((v) => v * tex.level));
    // Each mip's solid-angle-weighted mean, × level (the cube texel solid angle as Babylon's _AreaElement).
    const A = (x, y) => Math.atan2(x * y, Math.sqrt(x * x + y * y + 1));
    env.mipMeans = decoded.map((faces) => {
      const s = [0, 0, 0]; let w = 0;
      for (const f of faces) {
        const px = fromRGBD(f.rgba), n = f.width, h = 1 / n;
        for (let y = 0; y < n; y++) for (let x = 0; x < n; x++) {
          const u = (x + 0.5) / n * 2 - 1, v = (y + 0.5) / n * 2 - 1;
          const sa = A(u + h, v + h) - A(u - h, v + h) - A(u + h, v - h) + A(u - h, v - h);
          for (let k = 0; k < 3; k++) s[k] += sa * px[3 * (y * n + x) + k];
          w += sa;
        }
      }
      return s.map((v) => v / w * tex.level);
    });
  }
}
console.log(JSON.stringify({ babylon: pkg.version, rightHanded: scene.useRightHandedSystem, lights, env }));
engine.dispose();
