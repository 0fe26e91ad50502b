// What the viewer's Chromium tests share: headless Chromium (Debian's, or $CHROMIUM) drawing
// WebGL in software, and a screenshot's pixels counted in the page.
import { chromium } from 'playwright-core';

export function launchChromium() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
}

// Decodes a PNG screenshot in the page (which has the canvas to do it) and returns what
// `count(data, width, arg)` makes of its RGBA pixels. `count` is sent to the page as its
// source: it may use only its arguments.
export function countPixels(page, png, count, arg = null) {
  return page.evaluate(
    async ({ b64, source, arg }) => {
      const image = new Image();
      image.src = `data:image/png;base64,${b64}`;
      await image.decode();
      const canvas = Object.assign(document.createElement('canvas'), { width: image.width, height: image.height });
      const context = canvas.getContext('2d');
      context.drawImage(image, 0, 0);
      const data = context.getImageData(0, 0, image.width, image.height).data;
      return new Function('data', 'width', 'arg', `return (${source})(data, width, arg);`)(data, image.width, arg);
    },
    { b64: png.toString('base64'), source: count.toString(), arg },
  );
}
