// bwi-btcpp: load an XML tree in the real BehaviorTree.CPP and tick it, with scripted leaves.
//
// Our tests and bench/btcpp.py use it to check what we write and read against BT.CPP itself rather
// than against our reading of its rules. It registers every node of each <TreeNodesModel> it is given
// (Action, Condition, Decorator, Control, with their ports, types and defaults) as a node whose tick
// answers from a script, loads the file with BT.CPP's own parser, creates the tree and ticks it.
// Everything it sees is printed as JSON lines on stdout; it exits 0 when the file loaded and every
// tick ran, 1 when BT.CPP refused the file or threw while ticking, 2 on a usage error.
//
//   bwi-btcpp [--models FILE]... [--tree ID] [--ticks N] [--script JSON] [--placeholders] [--quiet] TREE.xml
//   bwi-btcpp --version      (the BT.CPP it was built with, as {"event": "version", "btcpp": "4.8.2"})
//
// --script is a JSON object: node name (or ID) -> list of statuses ("success", "failure", "running")
// returned one per tick, the last one repeated. A leaf without a script is RUNNING and SUCCESS in
// turn, so a loop goes one round per tick. A scripted node writes a value of its port's type to
// each of its output ports (0, false or ""), as a node body would, for the nodes that read them.
// --placeholders registers every other unknown ID as a scripted node (ports: its attributes), so the
// verdict is on the file's structure alone, as for files written for nodes we do not have.
// --quiet prints no tick, only at the end how many ran, the last status and the seconds they took.
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "behaviortree_cpp/bt_factory.h"
#include "behaviortree_cpp/contrib/json.hpp"
#include "behaviortree_cpp/loggers/abstract_logger.h"
#include "tinyxml2/tinyxml2.h"

using json = nlohmann::json;
using namespace BT;

namespace
{
struct Script
{
  json statuses = json::object();

  NodeStatus answer(const TreeNode& node, int& step) const
  {
    const json* list = nullptr;
    if(statuses.contains(node.name()))
      list = &statuses[node.name()];
    else if(statuses.contains(node.registrationName()))
      list = &statuses[node.registrationName()];
    if(!list || list->empty())
      return step++ % 2 == 0 ? NodeStatus::RUNNING : NodeStatus::SUCCESS;
    const auto i = std::min<size_t>(step++, list->size() - 1);
    const std::string s = (*list)[i].get<std::string>();
    if(s == "failure")
      return NodeStatus::FAILURE;
    if(s == "running")
      return NodeStatus::RUNNING;
    return NodeStatus::SUCCESS;
  }
};

Script script;
json reads = json::array();   // what the scripted nodes read from their input ports this tick
json ticked = json::array();  // each scripted leaf ticked this tick, in order, and what it returned
bool recording = true;        // --quiet: nothing is recorded, to time the ticks alone

// Read every input port the way a node body would, so a missing value or a bad conversion shows;
// write every output port the tree wires (a real node's write to an unwired one fails unseen).
void readInputs(TreeNode& node)
{
  const NodeConfig& config = static_cast<const TreeNode&>(node).config();
  if(!config.manifest)
    return;
  for(const auto& [name, info] : config.manifest->ports)
  {
    if(info.direction() != PortDirection::INPUT && config.output_ports.count(name))
    {
      const auto& type = info.type();
      Result written = type == typeid(int)    ? node.setOutput(name, 0) :
                       type == typeid(double) ? node.setOutput(name, 0.0) :
                       type == typeid(bool)   ? node.setOutput(name, false) :
                                                node.setOutput(name, std::string());
      if(!written)
        reads.push_back({ { "node", node.fullPath() }, { "port", name }, { "error", written.error() } });
    }
    if(info.direction() == PortDirection::OUTPUT)
      continue;
    json read = { { "node", node.fullPath() }, { "port", name } };
    const auto& type = info.type();
    std::string value, error;
    auto take = [&](auto result) {
      if(result)
        value = toStr(result.value());
      else
        error = result.error();
    };
    if(type == typeid(int))
      take(node.getInput<int>(name));
    else if(type == typeid(double))
      take(node.getInput<double>(name));
    else if(type == typeid(bool))
      take(node.getInput<bool>(name));
    else
      take(node.getInput<std::string>(name));
    if(error.empty())
      read["value"] = value;
    else
      read["error"] = error;
    if(recording)
      reads.push_back(read);
  }
}

class ScriptedAction : public ActionNodeBase
{
public:
  ScriptedAction(const std::string& name, const NodeConfig& config) : ActionNodeBase(name, config)
  {}
  NodeStatus tick() override
  {
    readInputs(*this);
    const NodeStatus s = script.answer(*this, step_);
    if(recording)
      ticked.push_back({ fullPath(), toStr(s) });
    return s;
  }
  void halt() override
  {
    resetStatus();
  }

private:
  int step_ = 0;
};

class ScriptedCondition : public ConditionNode
{
public:
  ScriptedCondition(const std::string& name, const NodeConfig& config) : ConditionNode(name, config)
  {}
  NodeStatus tick() override
  {
    readInputs(*this);
    NodeStatus s = script.answer(*this, step_);
    s = s == NodeStatus::RUNNING ? NodeStatus::FAILURE : s;
    if(recording)
      ticked.push_back({ fullPath(), toStr(s) });
    return s;
  }

private:
  int step_ = 0;
};

// A decorator or control of a model: reads its ports, then ticks its child (or children in order,
// as a Sequence with memory would) and returns what they return.
class PassingDecorator : public DecoratorNode
{
public:
  PassingDecorator(const std::string& name, const NodeConfig& config) : DecoratorNode(name, config)
  {}
  NodeStatus tick() override
  {
    readInputs(*this);
    const NodeStatus s = child_node_->executeTick();
    if(s != NodeStatus::RUNNING)
      resetChild();
    return s;
  }
};

class OrderedControl : public ControlNode
{
public:
  OrderedControl(const std::string& name, const NodeConfig& config) : ControlNode(name, config)
  {}
  NodeStatus tick() override
  {
    readInputs(*this);
    while(current_ < childrenCount())
    {
      const NodeStatus s = children_nodes_[current_]->executeTick();
      if(s == NodeStatus::RUNNING)
        return s;
      if(s == NodeStatus::FAILURE)
      {
        resetChildren();
        current_ = 0;
        return s;
      }
      current_++;
    }
    resetChildren();
    current_ = 0;
    return NodeStatus::SUCCESS;
  }
  void halt() override
  {
    current_ = 0;
    ControlNode::halt();
  }

private:
  size_t current_ = 0;
};

PortInfo makePort(PortDirection direction, const std::string& type)
{
  if(type == "int")
    return PortInfo(direction, typeid(int), GetAnyFromStringFunctor<int>());
  if(type == "double" || type == "float")
    return PortInfo(direction, typeid(double), GetAnyFromStringFunctor<double>());
  if(type == "bool")
    return PortInfo(direction, typeid(bool), GetAnyFromStringFunctor<bool>());
  if(type == "std::string")
    return PortInfo(direction, typeid(std::string), GetAnyFromStringFunctor<std::string>());
  return PortInfo(direction);  // a type BT.CPP cannot know here: any value goes
}

void registerNode(BehaviorTreeFactory& factory, NodeType type, const std::string& id,
                  const PortsList& ports)
{
  if(factory.builtinNodes().count(id) || factory.manifests().count(id))
    return;
  TreeNodeManifest manifest{ type, id, ports, {} };
  NodeBuilder builder;
  switch(type)
  {
    case NodeType::CONDITION:
      builder = [](const std::string& n, const NodeConfig& c) {
        return std::make_unique<ScriptedCondition>(n, c);
      };
      break;
    case NodeType::DECORATOR:
      builder = [](const std::string& n, const NodeConfig& c) {
        return std::make_unique<PassingDecorator>(n, c);
      };
      break;
    case NodeType::CONTROL:
      builder = [](const std::string& n, const NodeConfig& c) {
        return std::make_unique<OrderedControl>(n, c);
      };
      break;
    default:
      builder = [](const std::string& n, const NodeConfig& c) {
        return std::make_unique<ScriptedAction>(n, c);
      };
  }
  factory.registerBuilder(manifest, builder);
}

// Register the Action/Condition/Decorator/Control models of a file's <TreeNodesModel>.
void registerModels(BehaviorTreeFactory& factory, const tinyxml2::XMLElement* root)
{
  const std::map<std::string, NodeType> kinds = { { "Action", NodeType::ACTION },
                                                  { "Condition", NodeType::CONDITION },
                                                  { "Decorator", NodeType::DECORATOR },
                                                  { "Control", NodeType::CONTROL } };
  const std::map<std::string, PortDirection> directions = {
    { "input_port", PortDirection::INPUT },
    { "output_port", PortDirection::OUTPUT },
    { "inout_port", PortDirection::INOUT }
  };
  for(auto models = root->FirstChildElement("TreeNodesModel"); models;
      models = models->NextSiblingElement("TreeNodesModel"))
  {
    for(auto model = models->FirstChildElement(); model; model = model->NextSiblingElement())
    {
      auto kind = kinds.find(model->Name());
      const char* id = model->Attribute("ID");
      if(kind == kinds.end() || !id)
        continue;
      PortsList ports;
      for(auto port = model->FirstChildElement(); port; port = port->NextSiblingElement())
      {
        auto direction = directions.find(port->Name());
        const char* name = port->Attribute("name");
        if(direction == directions.end() || !name)
          continue;
        const char* type = port->Attribute("type");
        PortInfo info = makePort(direction->second, type ? type : "");
        if(const char* def = port->Attribute("default"))
          info.setDefaultValue(std::string(def));
        ports[name] = info;
      }
      registerNode(factory, kind->second, id, ports);
    }
  }
}

// Every element under a <BehaviorTree> whose tag BT.CPP does not know becomes a scripted node, with
// the ports of all its uses together.
void registerPlaceholders(BehaviorTreeFactory& factory, const tinyxml2::XMLElement* root)
{
  std::set<std::string> trees;
  for(auto t = root->FirstChildElement("BehaviorTree"); t; t = t->NextSiblingElement("BehaviorTree"))
    if(t->Attribute("ID"))
      trees.insert(t->Attribute("ID"));
  std::map<std::string, std::pair<NodeType, PortsList>> found;
  std::function<void(const tinyxml2::XMLElement*)> visit = [&](const tinyxml2::XMLElement* el) {
    for(auto child = el->FirstChildElement(); child; child = child->NextSiblingElement())
    {
      std::string id = child->Name();
      if((id == "Action" || id == "Condition" || id == "Decorator" || id == "Control") &&
         child->Attribute("ID"))
        id = child->Attribute("ID");
      int children = 0;
      for(auto c = child->FirstChildElement(); c; c = c->NextSiblingElement())
        children++;
      if(id != "SubTree" && !trees.count(id))
      {
        auto& [type, ports] = found.try_emplace(id, children == 0 ? NodeType::ACTION :
                                                    children == 1 ? NodeType::DECORATOR :
                                                                    NodeType::CONTROL,
                                                PortsList{}).first->second;
        for(auto a = child->FirstAttribute(); a; a = a->Next())
        {
          const std::string name = a->Name();
          if(name != "ID" && name != "name" && name[0] != '_')
            ports[name] = PortInfo(PortDirection::INOUT);
        }
      }
      visit(child);
    }
  };
  for(auto t = root->FirstChildElement("BehaviorTree"); t; t = t->NextSiblingElement("BehaviorTree"))
    visit(t);
  for(const auto& [id, node] : found)
    registerNode(factory, node.first, id, node.second);
}

struct Changes : public StatusChangeLogger
{
  explicit Changes(TreeNode* root) : StatusChangeLogger(root)
  {}
  json list = json::array();
  void callback(Duration, const TreeNode& node, NodeStatus prev, NodeStatus status) override
  {
    list.push_back({ node.fullPath(), toStr(prev), toStr(status) });
  }
  void flush() override
  {}
};

int usage(const std::string& why)
{
  std::cerr << "usage: bwi-btcpp [--models FILE]... [--tree ID] [--ticks N] [--script JSON] "
               "[--placeholders] [--quiet] TREE.xml | --version\nbwi-btcpp: error: "
            << why << "\n";
  return 2;
}

void say(const json& line)
{
  std::cout << line.dump() << "\n" << std::flush;
}

// Halt the tree and end with `code`. BT.CPP halts every node of a tree it destroys, running each one's
// _onHalted, started or not; a script there that throws (`done = true` before `done` exists) would end the
// program from a destructor. That is not the file's verdict: it is said, and the destructor not run.
int leave(Tree& tree, int code)
{
  try
  {
    tree.haltTree();
  }
  catch(const std::exception& e)
  {
    say({ { "event", "halt_error" }, { "message", e.what() } });
    std::cout.flush();
    std::_Exit(code);
  }
  return code;
}

}  // namespace

int main(int argc, char** argv)
{
  std::vector<std::string> models;
  std::string tree_id, file;
  int ticks = 100;
  bool placeholders = false, quiet = false;
  for(int i = 1; i < argc; i++)
  {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if(arg == "--models")
      models.push_back(value());
    else if(arg == "--tree")
      tree_id = value();
    else if(arg == "--ticks")
      ticks = std::atoi(value().c_str());
    else if(arg == "--script")
    {
      try
      {
        script.statuses = json::parse(value());
      }
      catch(const std::exception& e)
      {
        return usage(std::string("--script is not JSON: ") + e.what());
      }
    }
    else if(arg == "--placeholders")
      placeholders = true;
    else if(arg == "--quiet")
      quiet = true;
    else if(arg == "--version")
    {
      say({ { "event", "version" }, { "btcpp", BWI_BTCPP_VERSION } });
      return 0;
    }
    else if(arg == "--help" || arg == "-h")
    {
      usage("no tree given");
      return 0;
    }
    else if(!arg.empty() && arg[0] == '-')
      return usage("unknown option " + arg);
    else
      file = arg;
  }
  if(file.empty())
    return usage("no tree given");

  BehaviorTreeFactory factory;
  try
  {
    models.push_back(file);
    for(const auto& path : models)
    {
      tinyxml2::XMLDocument doc;
      if(doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS || !doc.RootElement())
      {
        if(path == file)
          break;  // BT.CPP's own parser says why below
        return usage("cannot read models " + path);
      }
      registerModels(factory, doc.RootElement());
      if(placeholders && path == file)
        registerPlaceholders(factory, doc.RootElement());
    }
    if(!tree_id.empty())
      factory.registerBehaviorTreeFromFile(file);
  }
  catch(const std::exception& e)
  {
    say({ { "event", "refused" }, { "message", e.what() } });
    return 1;
  }
  Tree tree;
  try
  {
    tree = tree_id.empty() ? factory.createTreeFromFile(file) : factory.createTree(tree_id);
  }
  catch(const std::exception& e)
  {
    say({ { "event", "refused" }, { "message", e.what() } });
    return 1;
  }
  json nodes = json::array();
  tree.applyVisitor([&](const TreeNode* node) {
    nodes.push_back({ { "path", node->fullPath() },
                      { "id", node->registrationName() },
                      { "name", node->name() } });
  });
  say({ { "event", "loaded" }, { "nodes", nodes } });
  std::unique_ptr<Changes> logger = quiet ? nullptr : std::make_unique<Changes>(tree.rootNode());
  json none = json::array();
  json& changes_list = logger ? logger->list : none;
  recording = !quiet;
  const auto start = std::chrono::steady_clock::now();
  int n = 1;
  NodeStatus last = NodeStatus::IDLE;
  for(; n <= ticks; n++)
  {
    changes_list = json::array();
    reads = json::array();
    ticked = json::array();
    NodeStatus status;
    try
    {
      status = tree.tickOnce();  // as a robot's loop ticks it (Nav2 too): again at once while a node asks to be woken
    }
    catch(const std::exception& e)
    {
      say({ { "event", "error" }, { "tick", n }, { "message", e.what() } });
      return leave(tree, 1);
    }
    last = status;
    if(quiet)
    {
      if(status != NodeStatus::RUNNING)
        break;
      continue;
    }
    say({ { "event", "tick" },
          { "tick", n },
          { "status", toStr(status) },
          { "changes", changes_list },
          { "reads", reads },
          { "ticked", ticked } });
    if(status != NodeStatus::RUNNING)
      break;
  }
  if(quiet)
  {
    const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
    say({ { "event", "done" },
          { "ticks", std::min(n, ticks) },
          { "status", toStr(last) },
          { "seconds", took.count() } });
  }
  return leave(tree, 0);
}
