// Renders Foxglove Studio's App from the studio-base bundle with in-memory settings and
// one seeded layout. Query: ?layout=NAME (layouts/NAME.json, selected on start) plus
// Foxglove's own deep-link parameters (ds=remote-file&ds.url=..., time=...).
"use strict";
(async () => {
  const fox = self; // the bundle's exports live on the global object
  const query = new URLSearchParams(location.search);
  const name = query.get("layout");

  // Settings: no first-run dialogs, no network services, UTC clock.
  const settings = new Map([
    [fox.AppSetting.SHOW_OPEN_DIALOG_ON_STARTUP, false],
    [fox.AppSetting.HIDE_SIGN_IN_PROMPT, true],
    [fox.AppSetting.TELEMETRY_ENABLED, false],
    [fox.AppSetting.CRASH_REPORTING_ENABLED, false],
    [fox.AppSetting.UPDATES_ENABLED, false],
    [fox.AppSetting.LAUNCH_PREFERENCE, "web"],
    [fox.AppSetting.COLOR_SCHEME, "light"],
    [fox.AppSetting.TIMEZONE, "UTC"],
  ]);
  const watchers = new Map();
  const appConfiguration = {
    get: (key) => settings.get(key),
    async set(key, value) {
      settings.set(key, value);
      for (const cb of watchers.get(key) ?? []) cb(value);
    },
    addChangeListener(key, cb) {
      watchers.set(key, [...(watchers.get(key) ?? []), cb]);
    },
    removeChangeListener(key, cb) {
      watchers.set(key, (watchers.get(key) ?? []).filter((w) => w !== cb));
    },
  };

  // Layouts: one per storage namespace, kept in memory.
  let seed = [];
  if (name) {
    const res = await fetch(`layouts/${encodeURIComponent(name)}.json`);
    if (!res.ok) throw new Error(`layout ${name}: HTTP ${res.status}`);
    const data = await res.json();
    const savedAt = new Date(0).toISOString();
    seed = [{ id: name, name, permission: "CREATOR_WRITE", baseline: { data, savedAt },
              working: undefined, syncInfo: undefined }];
  }
  const namespaces = new Map();
  const ns = (key) => {
    if (!namespaces.has(key)) namespaces.set(key, new Map(seed.map((l) => [l.id, structuredClone(l)])));
    return namespaces.get(key);
  };
  const layoutStorage = {
    list: async (key) => [...ns(key).values()],
    get: async (key, id) => ns(key).get(id),
    put: async (key, layout) => (ns(key).set(layout.id, layout), layout),
    delete: async (key, id) => void ns(key).delete(id),
    importLayouts: async () => {},
    migrateUnnamespacedLayouts: async () => {},
  };

  // The layout is chosen by Foxglove's own layoutId deep link, which the app reads from
  // the window's address.
  if (name && !query.has("layoutId")) {
    query.set("layoutId", name);
    history.replaceState(null, "", `${location.pathname}?${query}`);
  }

  fox.overwriteFetch();
  await fox.waitForFonts();
  await fox.initI18n();
  ReactDOM.render(
    React.createElement(fox.App, {
      deepLinks: [location.href],
      dataSources: [new fox.RemoteDataSourceFactory(), new fox.McapLocalDataSourceFactory()],
      appConfiguration,
      layoutStorage,
      extensionLoaders: [],
      enableGlobalCss: true,
      enableLaunchPreferenceScreen: false,
    }),
    document.getElementById("root"),
  );
})().catch((err) => {
  console.error(`[host] ${err}`);
  document.body.textContent = `host failed: ${err}`;
});
