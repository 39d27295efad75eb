#include "html_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "detect/annotations.h"
#include "report/three_js.h"
#include "core/classes.h"

namespace dm::report {

namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string fmt(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  std::string s = b;
  // A value that rounds to zero is "0", not "-0".
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string measured(const quantify::DefectRecord& d, const std::string& key, int digits) {
  const auto* v = d.find(key);
  if (!v) return "";
  return fmt(v->value, digits) + " &plusmn; " + fmt(v->uncertainty, digits);
}

// The page's look on screen and on paper (A4, the map whole, a defect never split across pages).
constexpr const char* kStyle =
    "body{font-family:sans-serif;margin:2em;color:#222}table{border-collapse:collapse;margin:1em 0}"
    "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}td.l,th.l{text-align:left}"
    "td.z{color:#bbb}.defect{display:inline-block;vertical-align:top;margin:0 1.5em 1.5em 0;width:580px;font-size:13px}"
    ".defect img{max-width:570px;border:1px solid #999;display:block;margin:4px 0}.defect table{margin:4px 0;font-size:12px}"
    ".sw{display:inline-block;width:12px;height:12px;margin-right:4px}img.map{max-width:100%;border:1px solid #999}"
    "#map{position:relative;border:1px solid #999;overflow:hidden;background:white}"
    "#view3d{display:block;width:100%;height:600px;border:1px solid #999;cursor:grab;touch-action:none}"
    "#map svg{display:block;width:100%;height:auto;max-height:75vh;cursor:grab;touch-action:none}"
    "#map svg g.defect{cursor:pointer}#map svg g.defect:hover path{stroke:#000;stroke-width:3}"
    ".mapctl{position:absolute;top:6px;right:6px}.mapctl button{font-size:16px;width:2em;margin-left:2px}"
    ".note{color:#555;font-size:12px}.bl{color:#b35900}"
    "@media print{@page{size:A4 landscape;margin:12mm}body{margin:0;font-size:11px}.mapctl,.noprint{display:none}"
    "#map svg{max-height:none}#view3d{height:120mm}.defect{break-inside:avoid;page-break-inside:avoid;width:48%}"
    ".defect img{max-width:100%}h2{break-after:avoid;page-break-after:avoid}tr{break-inside:avoid}"
    "a{color:inherit;text-decoration:none}}";

// Pan and zoom of the inline map by its viewBox (wheel or buttons to zoom about a point, drag to pan, "fit" to
// see it whole), and a click on a defect takes the reader to its card. No library: a few lines of plain script.
constexpr const char* kMapScript = R"JS(
(function(){var box=document.getElementById('map');if(!box)return;var svg=box.querySelector('svg');if(!svg)return;
var W=svg.viewBox.baseVal.width,H=svg.viewBox.baseVal.height,v={x:0,y:0,w:W,h:H};
function set(){svg.setAttribute('viewBox',v.x+' '+v.y+' '+v.w+' '+v.h);}
function pt(e){var r=svg.getBoundingClientRect();return{x:v.x+(e.clientX-r.left)/r.width*v.w,y:v.y+(e.clientY-r.top)/r.height*v.h};}
function zoom(f,c){var nw=Math.min(W,Math.max(W/64,v.w/f)),k=nw/v.w;v.x=c.x-(c.x-v.x)*k;v.y=c.y-(c.y-v.y)*k;v.w=nw;v.h=v.h*k;set();}
svg.addEventListener('wheel',function(e){e.preventDefault();zoom(e.deltaY<0?1.25:0.8,pt(e));},{passive:false});
var drag=null;svg.addEventListener('pointerdown',function(e){drag={x:e.clientX,y:e.clientY,v:{x:v.x,y:v.y},moved:false};});
window.addEventListener('pointermove',function(e){if(!drag)return;var r=svg.getBoundingClientRect();
var dx=e.clientX-drag.x,dy=e.clientY-drag.y;if(Math.abs(dx)+Math.abs(dy)>3)drag.moved=true;
v.x=drag.v.x-dx/r.width*v.w;v.y=drag.v.y-dy/r.height*v.h;set();});
window.addEventListener('pointerup',function(){setTimeout(function(){drag=null;},0);});
box.querySelectorAll('.mapctl button').forEach(function(b){b.addEventListener('click',function(){var z=+b.dataset.z;
if(!z){v={x:0,y:0,w:W,h:H};set();}else zoom(z,{x:v.x+v.w/2,y:v.y+v.h/2});});});
svg.querySelectorAll('g.defect').forEach(function(g){g.addEventListener('click',function(){if(drag&&drag.moved)return;
var t=document.getElementById('d'+g.dataset.id);if(t)t.scrollIntoView({behavior:'smooth'});});});
})();
)JS";

// The 3D view: the labelled cloud as three.js points; drag to turn about the cloud's centre, wheel to come
// closer, click a defect point to go to its card. Its data are base64 in a JSON block beside it.
constexpr const char* kViewerScript = R"JS(
(function(){var cv=document.getElementById('view3d');if(!cv||!window.THREE)return;
var D=JSON.parse(document.getElementById('cloud3d').textContent);
function buf(s){var b=atob(s),u=new Uint8Array(b.length);for(var i=0;i<b.length;i++)u[i]=b.charCodeAt(i);return u.buffer;}
var pos=new Float32Array(buf(D.xyz)),col=new Uint8Array(buf(D.rgb)),inst=new Int16Array(buf(D.instance));
var g=new THREE.BufferGeometry();g.setAttribute('position',new THREE.BufferAttribute(pos,3));
g.setAttribute('color',new THREE.BufferAttribute(col,3,true));g.computeBoundingSphere();
var bs=g.boundingSphere,scene=new THREE.Scene();scene.background=new THREE.Color(0xffffff);
var pts=new THREE.Points(g,new THREE.PointsMaterial({size:2,vertexColors:true,sizeAttenuation:false}));scene.add(pts);
var cam=new THREE.PerspectiveCamera(45,cv.clientWidth/cv.clientHeight,bs.radius/200,bs.radius*50);
var up=new THREE.Vector3().fromArray(D.up).normalize();cam.up.copy(up);
var target=new THREE.Vector3().fromArray(D.centre),eye=new THREE.Vector3().fromArray(D.eye),dir=eye.clone().sub(target);
if(dir.lengthSq()<1e-6)dir.set(0,0,-1);dir.normalize();var dist=D.radius/Math.tan(22.5*Math.PI/180)*1.1;
function place(){cam.position.copy(target).addScaledVector(dir,dist);cam.lookAt(target);}
var r=new THREE.WebGLRenderer({canvas:cv,antialias:true,preserveDrawingBuffer:true});r.setPixelRatio(window.devicePixelRatio||1);
function size(){var w=cv.clientWidth,h=cv.clientHeight;r.setSize(w,h,false);cam.aspect=w/h;cam.updateProjectionMatrix();}
function draw(){place();r.render(scene,cam);}
size();draw();window.addEventListener('resize',function(){size();draw();});
var drag=null;cv.addEventListener('pointerdown',function(e){drag={x:e.clientX,y:e.clientY,moved:false};});
window.addEventListener('pointermove',function(e){if(!drag)return;var dx=e.clientX-drag.x,dy=e.clientY-drag.y;
if(Math.abs(dx)+Math.abs(dy)>2)drag.moved=true;drag.x=e.clientX;drag.y=e.clientY;
dir.applyAxisAngle(up,-dx*0.006);var right=new THREE.Vector3().crossVectors(up,dir).normalize();
var d2=dir.clone().applyAxisAngle(right,dy*0.006);if(Math.abs(d2.dot(up))<0.98)dir.copy(d2);draw();});
window.addEventListener('pointerup',function(e){if(drag&&!drag.moved)pick(e);drag=null;});
cv.addEventListener('wheel',function(e){e.preventDefault();dist*=e.deltaY<0?0.85:1/0.85;
dist=Math.min(Math.max(dist,bs.radius/50),bs.radius*10);draw();},{passive:false});
var ray=new THREE.Raycaster();ray.params.Points.threshold=D.point*2;var info=document.getElementById('view3dinfo');
function pick(e){var b=cv.getBoundingClientRect();
ray.setFromCamera(new THREE.Vector2((e.clientX-b.left)/b.width*2-1,-(e.clientY-b.top)/b.height*2+1),cam);
var hit=ray.intersectObject(pts).find(function(h){return inst[h.index]>=0;});
if(!hit){info.textContent='no defect there';return;}var id=inst[hit.index],card=document.getElementById('d'+id);
info.textContent='defect #'+id+(card?': '+card.querySelector('b').textContent:'');if(card)card.scrollIntoView({behavior:'smooth'});}
})();
)JS";

// The cloud's arrays as base64 in a JSON block (read by kViewerScript).
std::string cloudJson(const ReportCloud& c) {
  auto b64 = [](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    return detect::base64Encode(std::vector<unsigned char>(b, b + n));
  };
  std::ostringstream o;
  o << "{\"count\":" << c.instance.size() << ",\"point\":" << c.pointMm << ",\"up\":[" << c.up[0] << "," << c.up[1] << ","
    << c.up[2] << "],\"eye\":[" << c.eye[0] << "," << c.eye[1] << "," << c.eye[2] << "],\"centre\":[" << c.centre[0] << ","
    << c.centre[1] << "," << c.centre[2] << "],\"radius\":" << c.radius << ",\"xyz\":\""
    << b64(c.xyz.data(), c.xyz.size() * sizeof(float)) << "\",\"rgb\":\"" << b64(c.rgb.data(), c.rgb.size())
    << "\",\"instance\":\"" << b64(c.instance.data(), c.instance.size() * sizeof(std::int16_t)) << "\"}";
  return o.str();
}

void view3d(std::ostringstream& h, const ReportCloud& c) {
  if (c.instance.empty()) return;
  h << "<h2>3D view</h2>\n";
  const std::string_view three = threeJs();
  if (three.empty()) {
    h << "<p class=note>The 3D view was not built into this defectmap (three.js was not found at build time: run "
         "setup.sh); points.ply and points.las hold the labelled cloud.</p>\n";
    return;
  }
  h << "<p class=\"note noprint\">" << c.instance.size() << " points (every defect point, and an even share of the "
    << "rest), defects in their class colours. Drag to turn, wheel to come closer, click a defect to go to its card. "
    << "<span id=view3dinfo></span></p>\n<canvas id=view3d></canvas>\n<script type=\"application/json\" id=cloud3d>"
    << cloudJson(c) << "</script>\n<script>" << three << "\n</script>\n<script>" << kViewerScript << "</script>\n";
}

// The map's SVG as it goes inline: without an XML declaration.
std::string inlineSvg(std::string svg) {
  if (svg.rfind("<?xml", 0) == 0) svg.erase(0, svg.find("?>") + 2);
  return svg;
}

// One standard's grades over the defects it grades: how many in each grade, how many of them borderline.
void gradeSummary(std::ostringstream& h, const quantify::GradeTable& t, const std::vector<quantify::DefectRecord>& defects) {
  std::map<std::string, std::pair<int, int>> byGrade;  // grade -> (defects, borderline)
  int ungraded = 0;
  for (const auto& d : defects) {
    if (d.cls != t.cls) continue;
    bool found = false;
    for (const auto& g : d.grades)
      if (g.standard == t.id) ++byGrade[g.grade].first, byGrade[g.grade].second += g.borderline, found = true;
    ungraded += !found;
  }
  h << "<tr><td class=l rowspan=" << t.steps.size() << "><b>" << esc(t.id) << "</b><br><small>" << esc(t.title)
    << (t.source.empty() || t.source == t.title ? "" : "; " + esc(t.source)) << "</small></td><td class=l rowspan=" << t.steps.size() << ">" << kClasses[t.cls].label << " (" << esc(t.measure)
    << ")</td>";
  for (std::size_t i = 0; i < t.steps.size(); ++i) {
    const auto& st = t.steps[i];
    const auto it = byGrade.find(st.grade);
    const int n = it == byGrade.end() ? 0 : it->second.first, b = it == byGrade.end() ? 0 : it->second.second;
    if (i) h << "<tr>";
    h << "<td class=l>" << esc(st.grade) << "</td><td" << (n ? "" : " class=z") << ">" << n << "</td><td"
      << (b ? " class=bl" : " class=z") << ">" << b << "</td></tr>";
  }
  if (ungraded) h << "<tr><td colspan=5 class=\"l note\">" << ungraded << " " << kClasses[t.cls].label
                  << " not graded (no length or no measure)</td></tr>";
}

std::string widthText(const quantify::DefectRecord& d) {
  if (!isLineClass(d.cls)) return "";
  return d.belowResolution ? "&lt; " + fmt(d.resolutionLimitMm, 2) : measured(d, "mean_width_mm", 2);
}

// Its grades under the chosen standards; "no standard" where none of them grades its class.
std::string gradesText(const quantify::DefectRecord& d, const std::vector<quantify::GradeTable>& standards) {
  std::string out;
  for (const auto& g : d.grades)
    out += esc(g.standard) + ": " + esc(g.grade) +
           (g.borderline ? " <span class=bl>(borderline: " + esc(g.otherGrade) + ")</span>" : "") + "<br>";
  if (out.empty())
    out = std::any_of(standards.begin(), standards.end(), [&](const auto& t) { return t.cls == d.cls; })
              ? "not graded" : "no standard";
  return out;
}

// A nice tick step for a span: 1, 2 or 5 times a power of ten, about a fifth of it.
double tickStep(double span) {
  const double p = std::pow(10.0, std::floor(std::log10(std::max(span, 1e-9) / 5)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (span / (m * p) <= 6) return m * p;
  return 10 * p;
}

// The crack's width along it: each 5 mm cell's fused width with its 95 % band, the crack's mean dashed, and the
// resolution limit shaded where the images cannot tell a width from nothing. Inline SVG, no script.
std::string widthPlot(const quantify::DefectRecord& d) {
  if (!d.width || d.width->along.size() < 2) return "";
  const auto& a = d.width->along;
  const double W = 560, H = 150, l = 44, r = 10, t = 10, b = 30;
  const double xMax = std::max(a.back()[0], 1.0);
  double yMax = d.resolutionLimitMm;
  for (const auto& c : a) yMax = std::max(yMax, c[1] + c[2]);
  yMax = std::max(yMax, 0.05) * 1.05;
  auto X = [&](double v) { return l + v / xMax * (W - l - r); };
  auto Y = [&](double v) { return H - b - v / yMax * (H - t - b); };
  std::ostringstream o;
  o << "<svg class=widthplot xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
    << " " << H << "\" font-family=\"sans-serif\" font-size=\"10\">";
  if (d.resolutionLimitMm > 0)
    o << "<rect class=limit x=\"" << l << "\" y=\"" << fmt(Y(d.resolutionLimitMm), 1) << "\" width=\"" << W - l - r << "\" height=\""
      << fmt(Y(0) - Y(d.resolutionLimitMm), 1) << "\" fill=\"#eee\"><title>below the resolution limit, "
      << fmt(d.resolutionLimitMm, 2) << " mm</title></rect>";
  o << "<polygon class=band fill=\"#f4c7c3\" points=\"";
  for (const auto& c : a) o << fmt(X(c[0]), 1) << "," << fmt(Y(c[1] + c[2]), 1) << " ";
  for (auto it = a.rbegin(); it != a.rend(); ++it) o << fmt(X((*it)[0]), 1) << "," << fmt(Y(std::max(0.0, (*it)[1] - (*it)[2])), 1) << " ";
  o << "\"/><polyline class=width fill=\"none\" stroke=\"#c0392b\" stroke-width=\"1.5\" points=\"";
  for (const auto& c : a) o << fmt(X(c[0]), 1) << "," << fmt(Y(c[1]), 1) << " ";
  o << "\"/>";
  if (const auto* m = d.find("mean_width_mm"))
    o << "<line class=mean x1=\"" << l << "\" x2=\"" << W - r << "\" y1=\"" << fmt(Y(m->value), 1) << "\" y2=\"" << fmt(Y(m->value), 1)
      << "\" stroke=\"#333\" stroke-dasharray=\"4 3\"><title>mean " << fmt(m->value, 2) << " mm</title></line>";
  // Axes with ticks.
  o << "<g stroke=\"#333\"><line x1=\"" << l << "\" y1=\"" << Y(0) << "\" x2=\"" << W - r << "\" y2=\"" << Y(0) << "\"/><line x1=\"" << l
    << "\" y1=\"" << t << "\" x2=\"" << l << "\" y2=\"" << Y(0) << "\"/></g>";
  const double xs = tickStep(xMax), ys = tickStep(yMax);
  for (double v = 0; v <= xMax + 1e-9; v += xs)
    o << "<text x=\"" << fmt(X(v), 1) << "\" y=\"" << H - b + 12 << "\" text-anchor=\"middle\">" << fmt(v, xs < 1 ? 1 : 0) << "</text>";
  for (double v = 0; v <= yMax + 1e-9; v += ys)
    o << "<text x=\"" << l - 4 << "\" y=\"" << fmt(Y(v) + 3, 1) << "\" text-anchor=\"end\">" << fmt(v, ys < 0.1 ? 2 : 1) << "</text>";
  o << "<text x=\"" << (l + W - r) / 2 << "\" y=\"" << H - 3 << "\" text-anchor=\"middle\">along the crack (mm)</text>"
    << "<text x=\"10\" y=\"" << (t + H - b) / 2 << "\" text-anchor=\"middle\" transform=\"rotate(-90 10 " << (t + H - b) / 2
    << ")\">width (mm)</text></svg>";
  return o.str();
}

// How much larger or smaller the masks drew an area defect than its refined regions, over the views refined.
std::string maskVersusImage(const quantify::DefectRecord& d) {
  double mask = 0, image = 0;
  for (const auto& v : d.views)
    if (v.boundary == "image") mask += v.maskPixels, image += v.regionPixels;
  if (!(image > 0)) return "as large";
  const double pct = 100 * (mask / image - 1);
  return std::abs(pct) < 0.5 ? "as large" : fmt(std::abs(pct), 0) + " % " + (pct > 0 ? "larger" : "smaller");
}

// One defect: its crop, what was measured with the intervals, how it was voted and where it was seen, its grades.
void defectCard(std::ostringstream& h, const quantify::DefectRecord& d, const HtmlInput& in) {
  h << "<div class=defect id=\"d" << d.id << "\"><b>#" << d.id << " " << kClasses[d.cls].label << "</b>";
  if (!d.views.empty())
    h << " &mdash; " << esc(d.views[0].image) << " at " << fmt(d.views[0].distanceMm, 0) << " mm"
      << (d.views[0].truncated ? " (cut by the image border there)" : "");
  const auto it = in.crops.find(d.id);
  if (it != in.crops.end())
    h << "<img alt=\"defect " << d.id << "\" src=\"data:image/jpeg;base64," << detect::base64Encode(it->second) << "\">";
  h << widthPlot(d) << "<table>";
  auto row = [&](const std::string& k, const std::string& v) {
    if (!v.empty()) h << "<tr><th class=l>" << k << "</th><td class=l>" << v << "</td></tr>";
  };
  if (isLineClass(d.cls)) {
    row("length (mm)", measured(d, "length_mm", 1) + (d.lengthSource == "points"  ? " (from its points: no view holds it whole)"
                                                       : d.lengthSource == "trace" ? " (its trace fused over every view that detected it)"
                                                                                   : "") +
                            (d.openEnds > 0 ? std::string(", at least: ") + (d.openEnds == 1 ? "one end runs" : "both ends run") +
                                                  " beyond what the views saw"
                                            : ""));
    row("end to end (mm)", measured(d, "end_to_end_mm", 1));
    row("mean width (mm)", d.belowResolution ? "&lt; " + fmt(d.resolutionLimitMm, 2) + " (below what the images resolve)"
                                             : measured(d, "mean_width_mm", 2));
    row("max width (mm)", measured(d, "max_width_mm", 2));
    if (d.width)
      row("width from", "contrast " + fmt(1 - d.width->interiorReflectance, 2) + " &plusmn; " +
                            fmt(d.width->reflectanceUncertainty, 2) + " (" + esc(d.width->contrastSource) + "), " +
                            std::to_string(d.width->views) + " views, " + std::to_string(d.width->profiles) + " profiles");
  } else {
    const bool open = d.areaOpenShare >= quantify::kAreaOpenShare;  // a lower bound
    row("area (mm&sup2;)", (open ? "at least " : "") + measured(d, "area_mm2", 0) +
                               (d.areaSource == "points"  ? " (from its points: every view cuts it)"
                                : d.areaSource == "views" ? " (fused over the views: none holds it whole)"
                                                          : "") +
                               (open ? ", " + fmt(100 * d.areaOpenShare, 0) + " % of its outline beyond every view that detected it"
                                     : ""));
    int fromImage = 0;
    for (const auto& v : d.views) fromImage += v.boundary == "image";
    if (!d.views.empty())
      row("boundary", fromImage == 0 ? std::string("as the masks drew it (the images do not show it apart)")
                                     : "from the image in " + std::to_string(fromImage) + " of " +
                                           std::to_string(d.views.size()) + " views (the masks drew it " +
                                           maskVersusImage(d) + ")");
    row("length &times; width (mm)", measured(d, "length_mm", 0) + " &times; " + measured(d, "width_mm", 0));
  }
  row("votes", "measured in " + std::to_string(d.views.size()) + " views; detected in " + fmt(100 * d.meanVd, 0) +
                   " % of the views that see it, its class in " + fmt(100 * d.meanVc, 0) + " % of those");
  row("grades", gradesText(d, in.standards));
  h << "</table></div>\n";
}

}  // namespace

std::string htmlReport(const HtmlInput& in) {
  const auto& defects = *in.defects;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << esc(in.title) << "</title>\n<style>"
    << kStyle << "</style></head><body>\n";
  h << "<h1>" << esc(in.title) << "</h1>\n";
  // The header: what, who, when, how.
  const ReportHeader& hd = in.header;
  h << "<table class=header>";
  for (const auto& [k, v] : {std::pair{"Structure", hd.structure}, std::pair{"Element", hd.element},
                             std::pair{"Inspection date", hd.inspectionDate}, std::pair{"Inspector", hd.inspector},
                             std::pair{"Organisation", hd.organisation}, std::pair{"Sequence", hd.sequence},
                             std::pair{"Method", hd.method}, std::pair{"Device", hd.device},
                             std::pair{"Report generated", hd.generated}})
    if (!v.empty()) h << "<tr><th class=l>" << k << "</th><td class=l>" << esc(v) << "</td></tr>";
  h << "</table>\n<p>Scene: <code>" << esc(in.scene) << "</code></p>\n<table>";
  for (const auto& [k, v] : in.facts) h << "<tr><th class=l>" << esc(k) << "</th><td class=l>" << esc(v) << "</td></tr>";
  h << "</table>\n<h2>Summary</h2>\n<table><tr><th class=l>class</th><th>defects</th></tr>";
  int counts[kClassCount] = {};
  for (const auto& d : defects) ++counts[d.cls];
  for (int c = 0; c < kClassCount; ++c)
    if (counts[c]) h << "<tr><td class=l>" << kClasses[c].label << "</td><td>" << counts[c] << "</td></tr>";
  h << "<tr><th class=l>all</th><th>" << defects.size() << "</th></tr></table>\n";
  // By grade, under the standards chosen for the structure; the classes no chosen standard grades say so.
  if (!in.standards.empty()) {
    h << "<table class=grades><tr><th class=l>standard</th><th class=l>class (measure)</th><th class=l>grade</th>"
      << "<th>defects</th><th>of them borderline</th></tr>";
    for (const auto& t : in.standards) gradeSummary(h, t, defects);
    h << "</table>\n";
  }
  {
    std::string none;
    for (int c = 0; c < kClassCount; ++c) {
      if (!counts[c]) continue;
      const bool graded = std::any_of(in.standards.begin(), in.standards.end(), [&](const auto& t) { return t.cls == c; });
      if (!graded) none += (none.empty() ? "" : ", ") + std::string(kClasses[c].label) + " " + std::to_string(counts[c]);
    }
    if (!none.empty()) h << "<p class=note>No standard chosen for this structure grades: " << none << ".</p>\n";
  }
  h << "<p class=note>Borderline: the 95 % interval of the graded measure reaches a neighbouring grade.</p>\n";
  if (!in.mapSvg.empty())
    h << "<h2>Inspection map</h2>\n<p class=\"note noprint\">Wheel or + / &minus; to zoom, drag to pan, click a defect for "
         "its card.</p>\n<div id=map><div class=mapctl><button data-z=\"1.5\" title=\"zoom in\">+</button><button "
         "data-z=\"0.667\" title=\"zoom out\">&minus;</button><button data-z=\"0\" title=\"whole map\">&#8634;</button></div>\n"
      << inlineSvg(in.mapSvg) << "\n</div>\n";
  else if (!in.mapPng.empty())
    h << "<h2>Inspection map</h2>\n<img class=map alt=\"inspection map\" src=\"data:image/png;base64," << detect::base64Encode(in.mapPng) << "\">\n";
  view3d(h, in.cloud);
  h << "<h2>Defects</h2>\n<table><tr><th>id</th><th class=l>class</th><th>points</th><th>centroid (mm)</th>"
    << "<th>length (mm)</th><th>mean width (mm)</th><th>max width (mm)</th><th>area (mm&sup2;)</th><th class=l>grades</th><th class=l>image</th></tr>\n";
  for (const auto& d : defects) {
    h << "<tr><td><a href=\"#d" << d.id << "\">" << d.id << "</a></td><td class=l>" << kClasses[d.cls].label << "</td><td>" << d.points << "</td><td>"
      << fmt(d.centroid.x(), 0) << ", " << fmt(d.centroid.y(), 0) << ", " << fmt(d.centroid.z(), 0) << "</td><td>"
      << measured(d, "length_mm", 1) << "</td><td>" << widthText(d) << "</td><td>" << measured(d, "max_width_mm", 2)
      << "</td><td>" << measured(d, "area_mm2", 0) << "</td><td class=l>" << gradesText(d, in.standards) << "</td><td class=l>"
      << (d.views.empty() ? "" : esc(d.views[0].image)) << "</td></tr>\n";
  }
  h << "</table>\n<h2>Defects one by one</h2>\n<p class=note>Each crop is from the defect's representative view (the one "
       "that sees most of it), at that view's scale (the bar); the outline is its region there (for an area, as the "
       "image shows it), the dots a crack's centre line, and thin grey outlines other detections in the picture. "
       "Figures are fused over every view that measured it.</p>\n";
  for (const auto& d : defects) defectCard(h, d, in);
  h << "<p><small>Uncertainties are 95 % intervals from the pixel footprint, the image noise and the depth noise at the "
       "measured distance, and for crack widths the contrast's. Generated by defectmap.</small></p>\n";
  if (!in.mapSvg.empty()) h << "<script>" << kMapScript << "</script>\n";
  h << "</body></html>\n";
  return h.str();
}

}  // namespace dm::report
