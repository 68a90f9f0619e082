import puppeteer from 'puppeteer-core';
const b = await puppeteer.launch({executablePath:'/usr/bin/chromium', args:['--no-sandbox','--enable-unsafe-swiftshader']});
const p = await b.newPage(); await p.setViewport({width:1400,height:900});
p.on('console', m => console.log('console', m.type(), m.text()));
await p.goto('file://' + process.argv[2]); await p.waitForFunction(() => document.body.dataset.ready, {timeout: 120000});
if (process.argv[4]) await p.evaluate((t) => window.csqmiReport.setTime(Number(t)), process.argv[4]);
await p.screenshot({path: process.argv[3]}); console.log(JSON.stringify(await p.evaluate(() => window.csqmiReport.state())));
await b.close();
