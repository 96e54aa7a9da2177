// btnav view: the behaviour tree with live statuses. The running branch is highlighted down to the tip;
// visits that are not running are collapsed (click the triangle to open one); feedback follows each name.
"use strict";
(function (BT) {
  const KIND = { sequence: "seq", selector: "sel", parallel: "par", decorator: "dec" };

  class TreeView {
    constructor(box, tipLine, follow) {
      this.box = box; this.tipLine = tipLine; this.follow = follow;
      this.open = new Map(); // node id -> true/false chosen by the user (else the default rule)
      this.lastTip = null;
      box.addEventListener("click", (e) => {
        const tw = e.target.closest(".tw");
        if (!tw || !tw.dataset.id) return;
        const id = Number(tw.dataset.id);
        this.open.set(id, !this.isOpen(this.byId.get(id)));
        this.render();
      });
    }

    // Default: everything open but the visits that are not running.
    isOpen(node) {
      if (this.open.has(node.id)) return this.open.get(node.id);
      return !this.visits.has(node.id) || node.status === "running";
    }

    expandAll() { for (const id of this.byId.keys()) this.open.set(id, true); this.render(); }
    collapseInactive() { this.open.clear(); this.render(); }

    update(snap) { this.snap = snap; this.render(); }

    render() {
      const snap = this.snap;
      if (!snap) return;
      this.byId = new Map();
      const branch = new Set();
      const tipId = snap.tip ? snap.tip.id : null;
      const walk = (n) => { this.byId.set(n.id, n); n.children.forEach(walk); };
      walk(snap.tree);
      const visitsNode = this.byId.get(snap.visits_id);
      this.visits = new Set(visitsNode ? visitsNode.children.map((k) => k.id) : []);
      for (let n = snap.tree; n && n.status === "running"; n = n.children.find((k) => k.status === "running")) branch.add(n.id);
      const out = [];
      const row = (n, depth) => {
        const kids = n.children.length;
        const open = kids && this.isOpen(n);
        const cls = ["node", `st-${n.status}`, `kind-${n.kind}`];
        if (branch.has(n.id)) cls.push("on-branch");
        if (n.id === tipId) cls.push("tip");
        const tw = kids ? `<span class="tw ${open ? "opened" : "closed"}" data-id="${n.id}"></span>` : `<span class="tw"></span>`;
        const kind = KIND[n.kind] ? `<b class="kind k-${n.kind}">${KIND[n.kind]}</b>` : "";
        const hidden = kids && !open ? `<span class="count">(${countBelow(n)} below)</span>` : "";
        const fb = n.feedback && n.feedback !== n.name ? `<span class="fb">${BT.esc(n.feedback)}</span>` : "";
        out.push(
          `<div class="${cls.join(" ")}" role="treeitem" data-node="${n.id}" data-status="${n.status}" style="padding-left:${8 + depth * 16}px">` +
            `${tw}<i class="dot"></i>${kind}<span class="name">${BT.esc(n.name)}</span>${hidden}${fb}</div>`,
        );
        if (open) n.children.forEach((k) => row(k, depth + 1));
      };
      row(snap.tree, 0);
      this.box.innerHTML = out.join("");
      this.tipLine.innerHTML = snap.tip
        ? `<b>${BT.esc(snap.tip.name)}</b>${snap.tip.feedback ? ": " + BT.esc(snap.tip.feedback) : ""}`
        : `<span class="muted">${snap.status ? "the tree has finished: " + BT.esc(snap.tree.status) : "no behaviour running"}</span>`;
      if (this.follow.checked && tipId !== this.lastTip) {
        BT.scrollInto(this.box, this.box.querySelector(".node.tip"));
      }
      this.lastTip = tipId;
    }
  }

  function countBelow(n) { return n.children.reduce((k, c) => k + 1 + countBelow(c), 0); }

  BT.TreeView = TreeView;
})(window.BT);
