// The live view's page: the graph (active node highlighted), the nodes seen so far, the last
// events, the cycle statistics and rolling 10 s plots of the channels, drawn on canvases from
// the snapshots that arrive over the WebSocket. Self-contained like the report.
#include "mmca/ir/text.hpp"
#include "mmca/plot/plot.hpp"
#include "mmca/report/monitor.hpp"

namespace mmca::report {
namespace {

const char* kStyle = R"css(
body{font-family:Helvetica,Arial,sans-serif;margin:0;background:#fafafa;color:#222}
header{background:#263238;color:#fff;padding:10px 20px}header h1{margin:0;font-size:18px}
#conn{font-size:13px;color:#cfd8dc}main{display:flex;flex-wrap:wrap}
section{background:#fff;margin:10px;padding:8px 14px;border:1px solid #ddd;border-radius:4px}
h2{font-size:15px;margin:4px 0}table{font-size:12px;border-collapse:collapse}
td{padding:1px 8px;border-bottom:1px solid #eee}
#graph g.node.active path,#graph g.node.active polygon,#graph g.node.active ellipse{
fill:#ffe082;stroke:#e65100;stroke-width:3}
#seen li,#events li{font-size:12px}canvas{display:block;margin:4px 0}
)css";

// Keeps 10 s of samples per plotted value, groups channels by name ("arm[0]".."arm[5]" ->
// "arm"; every "model.NAME" into "model", drawn first), redraws at most once per animation frame.
const char* kScript = R"js(
var groups={}, order=[], hist=[], last=null, dirty=false, frames=0;
var colors=['#1f77b4','#ff7f0e','#2ca02c','#d62728','#9467bd','#8c564b','#e377c2','#7f7f7f'];
function group(name){if(name.indexOf('model.')==0) return 'model';
  var i=name.indexOf('['); if(i>0) return name.substring(0,i);
  i=name.indexOf('_'); return i>0?name.substring(0,i):name;}
function ensure(name){var g=group(name); if(!groups[g]){var c=document.createElement('canvas');
  c.width=420;c.height=150;c.id='plot-'+g;c.className='live-plot';
  var h=document.createElement('h2');h.textContent=g=='model'?'model variables':g;
  var P=document.getElementById('plots');
  if(g=='model'){P.insertBefore(c,P.firstChild);P.insertBefore(h,c);}
  else{P.appendChild(h);P.appendChild(c);}
  groups[g]={canvas:c,names:[]};order.push(g);}
  if(groups[g].names.indexOf(name)<0) groups[g].names.push(name);}
function draw(){dirty=false; if(!hist.length) return; var t1=hist[hist.length-1].t, t0=t1-10;
  order.forEach(function(g){var G=groups[g],c=G.canvas,x=c.getContext('2d'),lo=1e300,hi=-1e300;
    hist.forEach(function(s){G.names.forEach(function(n){var v=s.v[n];if(v<lo)lo=v;if(v>hi)hi=v;});});
    if(!(hi>lo)){lo-=1;hi+=1;} var W=c.width-60,H=c.height-20;
    x.clearRect(0,0,c.width,c.height);x.strokeStyle='#999';x.strokeRect(50,5,W,H);
    x.fillStyle='#333';x.font='10px sans-serif';x.fillText(hi.toPrecision(3),2,12);
    x.fillText(lo.toPrecision(3),2,H+5);x.fillText((t0>0?t0:0).toFixed(1)+' s',50,H+17);
    x.fillText(t1.toFixed(1)+' s',W+20,H+17);
    G.names.forEach(function(n,k){x.strokeStyle=colors[k%colors.length];x.beginPath();
      hist.forEach(function(s,i){var px=50+(s.t-t0)/10*W,py=5+H-(s.v[n]-lo)/(hi-lo)*H;
        if(i)x.lineTo(px,py);else x.moveTo(px,py);});x.stroke();});});}
function update(s){frames++;document.getElementById('frames').textContent=frames;
  document.querySelectorAll('#graph g.node').forEach(function(g){
    g.classList.toggle('active',g.id==='node-'+s.node);});
  document.getElementById('node').textContent=s.node;
  document.getElementById('t').textContent=s.t.toFixed(2)+' s';
  document.getElementById('tin').textContent=s.time_in_node.toFixed(2)+' s';
  document.getElementById('cycles').textContent=s.cycles;
  var st=s.stats;document.getElementById('jitter').textContent=
    st.jitter_us.p50.toFixed(1)+' / '+st.jitter_us.p99.toFixed(1)+' / '+st.jitter_us.max.toFixed(1)+' us';
  document.getElementById('overruns').textContent=st.overruns;
  document.getElementById('viewers').textContent=s.viewers;
  if(s.node!==last&&s.node){last=s.node;var li=document.createElement('li');
    li.className='seen-node';li.setAttribute('data-node',s.node);
    li.textContent=s.node+' at t = '+s.t.toFixed(2)+' s';document.getElementById('seen').appendChild(li);}
  var ev=document.getElementById('events');ev.innerHTML='';
  s.events.slice().reverse().forEach(function(e){var li=document.createElement('li');
    li.textContent='t='+e.t.toFixed(2)+' '+e.from+(e.kind==='ignored'?': '+e.event+' ignored':
      ' -['+e.event+']-> '+e.to);ev.appendChild(li);});
  var names=Object.keys(s.values); if(names.length){names.forEach(ensure);
    if(!hist.length||s.values_t>hist[hist.length-1].t) hist.push({t:s.values_t,v:s.values});
    while(hist.length&&hist[0].t<s.values_t-10) hist.shift();
    if(!dirty){dirty=true;requestAnimationFrame(draw);}}}
function connect(){var ws=new WebSocket('ws://'+location.host+'/ws');
  ws.onopen=function(){document.getElementById('conn').textContent='live';};
  ws.onmessage=function(m){update(JSON.parse(m.data));};
  ws.onclose=function(){document.getElementById('conn').textContent='disconnected (the run ended?)';};}
connect();
)js";

}  // namespace

std::string live_page(const std::string& title, const std::string& graph_svg) {
  const std::string t = ir::xml_escape(title);
  return std::string("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>") +
         t + " — MMCA live</title><style>" + kStyle + "</style></head><body>\n<header><h1>" + t +
         " — live</h1><span id=\"conn\">connecting…</span></header>\n<main>\n"
         "<section id=\"graph\"><h2>Automaton</h2>" +
         graph_svg +
         "</section>\n<section><h2>Status</h2><table>"
         R"(<tr><td>node</td><td id="node"></td></tr><tr><td>engine time</td><td id="t"></td>)"
         "</tr><tr><td>time in node</td><td id=\"tin\"></td></tr><tr><td>cycles</td><td "
         R"(id="cycles"></td></tr><tr><td>jitter p50/p99/max</td><td id="jitter"></td></tr>)"
         "<tr><td>overruns</td><td id=\"overruns\"></td></tr><tr><td>viewers</td><td "
         R"(id="viewers"></td></tr><tr><td>frames received</td><td id="frames">0</td></tr>)"
         "</table><h2>Nodes seen</h2><ol id=\"seen\"></ol><h2>Last events</h2><ul "
         "id=\"events\"></ul></section>\n<section id=\"plots\"></section>\n</main>\n<script>" +
         kScript + "</script></body></html>\n";
}

}  // namespace mmca::report
